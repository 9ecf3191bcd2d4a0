<?xml version="1.0"?>
<!-- The MAVLink common.xml messages PX4 streams that pymavlink 2.4.50 lacks (ESC_INFO 290,
     ESC_STATUS 291), field for field as MAVLink's published definitions. Used by the tests to
     recompute CRC_EXTRA the way mavgen does and to generate a decoding dialect; the encoder's
     layouts are in fcu/mavlink/wire.py. -->
<mavlink>
  <version>3</version>
  <dialect>0</dialect>
  <messages>
    <message id="290" name="ESC_INFO">
      <description>ESC information for lower rate streaming.</description>
      <field type="uint8_t" name="index" instance="true">Index of the first ESC in this message.</field>
      <field type="uint64_t" name="time_usec" units="us">Timestamp.</field>
      <field type="uint16_t" name="counter">Counter of data packets received.</field>
      <field type="uint8_t" name="count">Total number of ESCs in all messages of this type.</field>
      <field type="uint8_t" name="connection_type">Connection type protocol for all ESC.</field>
      <field type="uint8_t" name="info" display="bitmask">Online/offline status of each ESC.</field>
      <field type="uint16_t[4]" name="failure_flags" display="bitmask">Bitmap of ESC failure flags.</field>
      <field type="uint32_t[4]" name="error_count">Number of reported errors by each ESC since boot.</field>
      <field type="int16_t[4]" name="temperature" units="cdegC" invalid="[INT16_MAX]">Temperature of each ESC.</field>
    </message>
    <message id="291" name="ESC_STATUS">
      <description>ESC information for higher rate streaming.</description>
      <field type="uint8_t" name="index" instance="true">Index of the first ESC in this message.</field>
      <field type="uint64_t" name="time_usec" units="us">Timestamp.</field>
      <field type="int32_t[4]" name="rpm" units="rpm">Reported motor RPM from each ESC.</field>
      <field type="float[4]" name="voltage" units="V">Voltage measured from each ESC.</field>
      <field type="float[4]" name="current" units="A">Current measured from each ESC.</field>
    </message>
  </messages>
</mavlink>

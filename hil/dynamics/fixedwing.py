"""PX4 SIH's airplane (SIH_VEHICLE_TYPE 1, airframe 10041 ``sihsim_airplane``) as a VehicleModel.

Actuator interface (what the control allocator publishes for airframe 10041: CA_AIRFRAME 1,
CA_ROTOR_COUNT 1, CA_SV_CS_COUNT 3):

========== =============================== ===================================================
slot        PX4 configuration               meaning of a positive command
========== =============================== ===================================================
motors[0]   CA_ROTOR0 (pusher/puller, +x)   throttle in [0, 1]: thrust SIH_T_MAX·u along body +x
servos[0]   CA_SV_CS0_TYPE 1 (Left Aileron) left aileron trailing edge up, right aileron down
            CA_SV_CS0_TRQ_R −0.5            (SIH links both): rolls LEFT (negative roll)
servos[1]   CA_SV_CS1_TYPE 3 (Elevator)     trailing edge up: pitches nose UP
            CA_SV_CS1_TRQ_P +1
servos[2]   CA_SV_CS2_TYPE 4 (Rudder)       trailing edge right: yaws nose RIGHT
            CA_SV_CS2_TRQ_Y +1
========== =============================== ===================================================

This is PX4's control-surface convention (horizontal surfaces: positive = trailing edge up;
vertical surfaces: positive = trailing edge right), so the signs of the CA_SV_CS*_TRQ_* values
above hold: an allocator using that effectiveness gets a negative servos[0] for a positive
(right) roll demand. Full scale ±1 is ±15° of deflection (SIH's FLAP_MAX). NaN motor = stopped,
NaN servo = centred; values outside the range are clamped.
"""

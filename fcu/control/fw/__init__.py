"""Fixed-wing controllers (PX4 rc.fw_apps: fw_rate_control, fw_att_control, fw_pos_control with
TECS and NPFG)."""

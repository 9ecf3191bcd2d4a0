"""PWM outputs: Linux sysfs PWM, PCA9685 over I2C (smbus2), pigpio (optional)."""

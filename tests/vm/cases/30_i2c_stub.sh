# i2c-dev on a real kernel: i2c-stub (SMBus only) at 0x40 (PCA9685) and 0x76 (MS5837); the drivers run through
# platform::I2cDev's SMBus fallback and the registers are read back through /dev/i2c-N.
set -e
i2c_stub_vmtest

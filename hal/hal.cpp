// hal/ is interfaces only; this unit makes sure every header compiles on its own.
#include "hal/buses.hpp"
#include "hal/clock.hpp"
#include "hal/devices.hpp"
#include "hal/status.hpp"

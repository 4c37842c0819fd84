// Planted: io may not include sim (private spelling).
#include "sim/simulator_private.h"

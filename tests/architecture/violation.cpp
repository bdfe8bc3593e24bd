// Not compiled: the input of architecture.catches_a_violation, checked as if
// it were a file of firmware/runtime (which may not include a backend).
#include "stewart/runtime/runtime.hpp"
#include "stewart/sim/plant.hpp"

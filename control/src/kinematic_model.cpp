#include <sca/control/kinematic_model.hpp>

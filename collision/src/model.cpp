#include <sca/collision/model.hpp>

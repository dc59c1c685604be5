#include <sca/runner/episode.hpp>

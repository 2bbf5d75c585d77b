#include "core/recording.hpp"

#pragma once
// Fixture: a core header that includes only core and third-party headers.
#include <vector>

#include <Eigen/Core>

#include "core/errors.h"

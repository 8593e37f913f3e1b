#pragma once
// Fixture: sim may include core.
#include "core/geometry.h"

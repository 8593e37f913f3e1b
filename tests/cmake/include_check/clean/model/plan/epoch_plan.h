#pragma once
// Fixture: model_plan (model/plan/) may include core only.
#include "core/geometry.h"

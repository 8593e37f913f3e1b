#pragma once
// Fixture: model may include model_plan.
#include "model/plan/epoch_plan.h"

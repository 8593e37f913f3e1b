#pragma once
// Fixture: model_plan includes a model header (angle brackets count too): a
// forbidden include, and with model/trainer.h a cycle model <-> model_plan.
#include <model/trainer.h>

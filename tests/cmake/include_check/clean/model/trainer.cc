// Fixture: model may include core and model_plan (model/plan/), and libtorch.
#include <torch/torch.h>

#include "core/errors.h"
#include "model/plan/epoch_plan.h"

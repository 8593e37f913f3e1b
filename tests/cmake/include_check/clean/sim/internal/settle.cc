// Fixture: a module's internal/ file may include its own and its allowed headers.
#include "core/errors.h"
#include "sim/scene.h"

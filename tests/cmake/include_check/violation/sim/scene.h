#pragma once
// Fixture: a clean sim header (sim may include core).
#include "core/pod.h"

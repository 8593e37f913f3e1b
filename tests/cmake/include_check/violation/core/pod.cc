// Fixture: core includes a sim header, which DESIGN.md §2 forbids.
#include "core/pod.h"

#include "sim/scene.h"

#pragma once
// Fixture: a core header without stowsim includes.
#include <stdexcept>

#pragma once
// Fixture: a clean core header.
#include <string>

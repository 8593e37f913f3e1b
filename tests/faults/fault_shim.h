#pragma once
/// @file The fault shim's one function for a program it is linked into
/// (tests/faults/fault_shim.cc): sets what it does, as STOWSIM_FAULT would
/// ("count:PATH", "kill:N", "enospc:N", or "" for nothing), and restarts its
/// count. For a forked child, before it writes.

extern "C" void stowsim_fault_shim_set(const char* spec);

// Libraries that task_registry_test loads to see them refused. Built twice: with
// E2DC_BAD_LIBRARY_TAKEN it registers a task under a core task's name (hopper); without, it
// registers nothing.
#include <memory>
#include <string>

#include "e2dc/sim/task_registry.h"

#ifdef E2DC_BAD_LIBRARY_TAKEN
namespace {
const e2dc::sim::TaskRegistrar kTaken({"hopper", 1, 1, "", "a second hopper"},
                                      [](const std::string&, std::string* error) {
                                        *error = "never made";
                                        return std::unique_ptr<e2dc::sim::Task>();
                                      });
}  // namespace
#endif

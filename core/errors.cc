#include "core/errors.h"

namespace stowsim {

void ThrowInputError(const std::string& file, const std::string& field, const std::string& value,
                     const std::string& rule) {
  throw InputError(file + ": " + field + " = " + value + ", " + rule);
}

}  // namespace stowsim

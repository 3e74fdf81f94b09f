// Building stacks in tests from JSON text (the same path users take).
#pragma once

#include <string>

#include "strata/material_io.h"
#include "strata/stack.h"

namespace strata::test {

inline Stack stack_from_json(const std::string& text) { return Stack(parse_material_text(text, "<test>")); }

}  // namespace strata::test

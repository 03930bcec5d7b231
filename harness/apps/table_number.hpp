#pragma once
// Numbers in wabench's printed tables: 4 significant digits, "-" where there is none.

#include <cmath>
#include <string>

#include "controller/number_text.hpp"

namespace wabench::apps {

inline std::string table_number(double v) {
  if (!std::isfinite(v)) return "-";
  return controller::number_text_significant(v, 4);
}

}  // namespace wabench::apps

// The const overload of a record's visit_fields (CaseStatus, Metrics, Sample): the mutable overload, the
// one list of fields, run on a const record with every field handed on as a const reference.
#pragma once

#include <utility>

namespace common {

template <class Record, class V>
void visit_fields_const(const Record& r, V&& v) {
  const_cast<Record&>(r).visit_fields(
      [&](const char* key, auto& field, auto&&... rest) { v(key, std::as_const(field), rest...); });
}

}  // namespace common

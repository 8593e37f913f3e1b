#include "io/internal/field_table.h"

#include "core/errors.h"

namespace stowsim::io::internal {

bool ReadContext::Wanted(const std::string& name) const {
  if (only.empty()) return true;
  const std::string path = prefix + name;
  for (const std::string& selected : only) {
    if (selected == path) return true;
    // A selected group selects everything below it, and a selected path the groups above it.
    if (path.compare(0, selected.size() + 1, selected + "/") == 0) return true;
    if (selected.compare(0, path.size() + 1, path + "/") == 0) return true;
  }
  return false;
}

void CheckShape(ReadContext* context, const Node& node, const std::string& name,
                const std::vector<hsize_t>& dims, const Shape& shape, const std::string& rule) {
  bool ok = dims.size() == shape.size();
  for (size_t i = 0; ok && i < dims.size(); ++i) {
    int64_t expected = shape[i].size;
    if (shape[i].name) {
      const auto it = context->extents.find(shape[i].name);
      if (it != context->extents.end()) expected = it->second;
    }
    ok = expected < 0 || dims[i] == static_cast<hsize_t>(expected);
  }
  if (!ok) {
    std::string value = "shape [";
    for (size_t i = 0; i < dims.size(); ++i) value += (i ? ", " : "") + std::to_string(dims[i]);
    ThrowInputError(context->file, node.Child(name), value + "]", rule);
  }
  for (size_t i = 0; i < dims.size(); ++i) {
    if (shape[i].name) context->extents.emplace(shape[i].name, static_cast<int64_t>(dims[i]));
  }
}

std::vector<hsize_t> WriteDims(const Shape& shape, size_t count) {
  hsize_t fixed = 1;
  for (const Dim& d : shape)
    if (d.size >= 0 && !d.name) fixed *= static_cast<hsize_t>(d.size);
  std::vector<hsize_t> dims;
  for (const Dim& d : shape) {
    dims.push_back(d.size >= 0 && !d.name ? static_cast<hsize_t>(d.size)
                                          : (fixed > 0 ? count / fixed : 0));
  }
  return dims;
}

}  // namespace stowsim::io::internal

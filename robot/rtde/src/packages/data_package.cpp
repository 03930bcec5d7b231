#include "robot/rtde/packages/data_package.hpp"

namespace wabench::rtde {

void DataPackageView::encode(std::vector<std::uint8_t>& out) const {
  const std::size_t start = begin_package(out, kType);
  ByteWriter writer(out);
  writer.put_u8(recipe_id);
  writer.put_bytes(fields);
  end_package(out, start);
}

DataPackageView DataPackageView::decode(ByteSpan package) {
  ByteReader reader = open_package(package, kType);
  DataPackageView view;
  view.recipe_id = reader.u8("DATA_PACKAGE recipe id");
  view.fields = reader.bytes(reader.remaining(), "DATA_PACKAGE fields");
  return view;
}

}  // namespace wabench::rtde

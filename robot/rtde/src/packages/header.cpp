#include "robot/rtde/packages/header.hpp"

#include <string>

namespace wabench::rtde {

std::string_view package_type_name(PackageType type) {
  switch (type) {
    case PackageType::kRequestProtocolVersion:
      return "REQUEST_PROTOCOL_VERSION";
    case PackageType::kGetUrcontrolVersion:
      return "GET_URCONTROL_VERSION";
    case PackageType::kTextMessage:
      return "TEXT_MESSAGE";
    case PackageType::kDataPackage:
      return "DATA_PACKAGE";
    case PackageType::kControlPackageSetupOutputs:
      return "CONTROL_PACKAGE_SETUP_OUTPUTS";
    case PackageType::kControlPackageSetupInputs:
      return "CONTROL_PACKAGE_SETUP_INPUTS";
    case PackageType::kControlPackageStart:
      return "CONTROL_PACKAGE_START";
    case PackageType::kControlPackagePause:
      return "CONTROL_PACKAGE_PAUSE";
  }
  return "UNKNOWN";
}

bool is_known_package_type(std::uint8_t code) {
  return package_type_name(static_cast<PackageType>(code)) != "UNKNOWN";
}

PackageHeader read_header(ByteSpan bytes) {
  ByteReader reader(bytes);
  PackageHeader header;
  header.size = reader.u16("package size");
  header.type = static_cast<PackageType>(reader.u8("package type"));
  return header;
}

PackageType package_type(ByteSpan package) {
  return read_header(package).type;
}

ByteReader open_package(ByteSpan package, PackageType expected) {
  const PackageHeader header = read_header(package);
  const std::string name(package_type_name(expected));
  if (header.type != expected) {
    throw ProtocolError("expected a " + name + " package ('" +
                        std::string(1, static_cast<char>(expected)) + "'), got type byte " +
                        std::to_string(static_cast<unsigned>(header.type)));
  }
  if (header.size != package.size()) {
    throw ProtocolError(name + " size field says " + std::to_string(header.size) +
                        " bytes but the package has " + std::to_string(package.size()));
  }
  return ByteReader(package.subspan(kHeaderSize, package.size() - kHeaderSize));
}

std::size_t begin_package(std::vector<std::uint8_t>& out, PackageType type) {
  const std::size_t start = out.size();
  ByteWriter writer(out);
  writer.put_u16(0);  // patched by end_package once the payload length is known
  writer.put_u8(static_cast<std::uint8_t>(type));
  return start;
}

void end_package(std::vector<std::uint8_t>& out, std::size_t start) {
  const std::size_t size = out.size() - start;
  if (size > kMaxPackageSize) {
    const auto type = static_cast<PackageType>(out[start + 2]);
    out.resize(start);  // leave the buffer as it was before begin_package
    throw ProtocolError(std::string(package_type_name(type)) + " would be " + std::to_string(size) +
                        " bytes, more than the 65535 a package can hold");
  }
  ByteWriter(out).patch_u16(start, static_cast<std::uint16_t>(size));
}

}  // namespace wabench::rtde

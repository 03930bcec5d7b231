// libFuzzer entry point: arbitrary bytes through the framer and every RTDE decoder.
//
// Contract checked: decoders either succeed or throw ProtocolError (any other exception, a crash
// or a sanitizer report is a bug), and a message that decodes re-encodes to the very same bytes
// wherever the encoding is canonical (everything except the bool flags, where any nonzero byte
// reads as true).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "robot/rtde/framing.hpp"
#include "robot/rtde/packages.hpp"
#include "robot/rtde/recipe.hpp"

namespace {

using namespace wabench::rtde;

template <typename T>
void roundtrip_exact(ByteSpan package) {
  try {
    const T msg = T::decode(package);
    std::vector<std::uint8_t> out;
    msg.encode(out);
    if (out.size() != package.size() || !std::equal(out.begin(), out.end(), package.begin())) {
      __builtin_trap();
    }
  } catch (const ProtocolError&) {
  }
}

template <typename T>
void decode_only(ByteSpan package) {
  try {
    static_cast<void>(T::decode(package));
  } catch (const ProtocolError&) {
  }
}

// One field of every data type, as a runner's recipe would mix them.
const Recipe& fixed_recipe() {
  static const Recipe recipe(1, {{"b", FieldType::kBool},
                                 {"u8", FieldType::kUint8},
                                 {"u32", FieldType::kUint32},
                                 {"u64", FieldType::kUint64},
                                 {"i32", FieldType::kInt32},
                                 {"d", FieldType::kDouble},
                                 {"v3", FieldType::kVector3d},
                                 {"v6", FieldType::kVector6d},
                                 {"v6i", FieldType::kVector6Int32},
                                 {"v6u", FieldType::kVector6Uint32}});
  return recipe;
}

void decode_data(ByteSpan package) {
  roundtrip_exact<DataPackageView>(package);
  try {
    static std::vector<Value> values;  // reused, as in a control loop
    fixed_recipe().decode(package, values);
    std::vector<std::uint8_t> out;
    fixed_recipe().encode(values, out);
    if (out.size() != package.size()) {
      __builtin_trap();
    }
  } catch (const ProtocolError&) {
  }
}

// Every decoder, whatever the type byte says (the raw input is not framed).
void decode_all(ByteSpan package) {
  roundtrip_exact<ProtocolVersionRequest>(package);
  decode_only<ProtocolVersionReply>(package);
  roundtrip_exact<UrcontrolVersionRequest>(package);
  roundtrip_exact<UrcontrolVersionReply>(package);
  roundtrip_exact<TextMessage>(package);
  roundtrip_exact<SetupOutputsRequest>(package);
  roundtrip_exact<SetupOutputsReply>(package);
  roundtrip_exact<SetupInputsRequest>(package);
  roundtrip_exact<SetupInputsReply>(package);
  roundtrip_exact<StartRequest>(package);
  decode_only<StartReply>(package);
  roundtrip_exact<PauseRequest>(package);
  decode_only<PauseReply>(package);
  decode_data(package);
}

// Both directions' decoders of the package's own type, as a client or server would dispatch.
// (Feeding a framed package to all decoders would mostly exercise the type check, and each
// throw costs a syscall under AddressSanitizer.)
void decode_by_type(ByteSpan package) {
  switch (package_type(package)) {
    case PackageType::kRequestProtocolVersion:
      roundtrip_exact<ProtocolVersionRequest>(package);
      decode_only<ProtocolVersionReply>(package);
      break;
    case PackageType::kGetUrcontrolVersion:
      roundtrip_exact<UrcontrolVersionRequest>(package);
      roundtrip_exact<UrcontrolVersionReply>(package);
      break;
    case PackageType::kTextMessage:
      roundtrip_exact<TextMessage>(package);
      break;
    case PackageType::kControlPackageSetupOutputs:
      roundtrip_exact<SetupOutputsRequest>(package);
      roundtrip_exact<SetupOutputsReply>(package);
      break;
    case PackageType::kControlPackageSetupInputs:
      roundtrip_exact<SetupInputsRequest>(package);
      roundtrip_exact<SetupInputsReply>(package);
      break;
    case PackageType::kControlPackageStart:
      roundtrip_exact<StartRequest>(package);
      decode_only<StartReply>(package);
      break;
    case PackageType::kControlPackagePause:
      roundtrip_exact<PauseRequest>(package);
      decode_only<PauseReply>(package);
      break;
    case PackageType::kDataPackage:
      decode_data(package);
      break;
    default:
      break;  // unknown types: a client reports them, nothing to decode
  }
}

}  // namespace

// Name fixed by libFuzzer.
extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming)
    const std::uint8_t* data, std::size_t size) {
  const ByteSpan input(data, size);
  decode_all(input);
  if (size == 0) {
    return 0;
  }

  // The first byte picks the chunk size, the rest is the stream.
  const std::size_t chunk = 1 + data[0] % 64U;
  Framer framer(1024);
  try {
    for (std::size_t pos = 1; pos < size; pos += chunk) {
      framer.feed(input.subspan(pos, std::min(chunk, size - pos)));
      while (const auto package = framer.next()) {
        const PackageHeader header = read_header(*package);
        if (header.size != package->size() || package->size() < kHeaderSize ||
            package->size() > framer.max_package_size()) {
          __builtin_trap();
        }
        decode_by_type(*package);
      }
    }
  } catch (const ProtocolError&) {
  }
  return 0;
}

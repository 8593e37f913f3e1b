// Fuzz target "checkpoint": a checkpoint file (model/checkpoint.h) through
// the checkpoint reader, twice: the bytes as they are (the header and the
// checksum trailer are checked first), and the same payload under a valid
// trailer, so that the mutations reach libtorch's archive reader and the
// reading of the stored meta too. The network is a small one of the fuzz
// target's own (architecture kTinyNet), so that the corpus stays small.
#include <cstddef>
#include <cstdint>
#include <string>

#include <torch/torch.h>

#include "io/framing/checksum_trailer.h"
#include "model/checkpoint.h"
#include "tests/fuzz/checkpoint_tiny_net.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static stowsim::fuzz::TinyNet net;
  const std::string bytes = stowsim::fuzz::AsText(data, size);
  // The payload: the bytes without their trailer line when they end with one.
  const bool framed = size >= stowsim::io::kChecksumTrailerSize &&
                      bytes.compare(size - stowsim::io::kChecksumTrailerSize, 8, "xxh3-64=") == 0;
  const std::string payload =
      framed ? bytes.substr(0, size - stowsim::io::kChecksumTrailerSize) : bytes;
  const std::string reframed = stowsim::io::WithChecksumTrailer(payload);
  for (const std::string* file : {&bytes, &reframed}) {
    const std::string path = stowsim::fuzz::WriteScratch(
        "checkpoint.vvckpt", reinterpret_cast<const uint8_t*>(file->data()), file->size());
    stowsim::fuzz::RefusesOnlyWithInputError(
        "checkpoint", [&] { stowsim::model::LoadCheckpoint(path, *net, stowsim::fuzz::kTinyNet); });
    stowsim::fuzz::RefusesOnlyWithInputError("checkpoint",
                                             [&] { stowsim::model::ReadCheckpointMeta(path); });
  }
  return 0;
}

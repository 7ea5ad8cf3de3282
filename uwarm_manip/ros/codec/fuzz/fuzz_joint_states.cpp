// `make sanitize`: the JointState decoder under AddressSanitizer / UBSan on a corpus of
// serialized JointStates (the files named on the command line, written by
// make_corpus.py) and deterministic mutations of each: every truncation, every single-byte
// change to 0x00 / 0xff / +1, and every 4-byte-aligned word replaced by hostile lengths
// (0, 1, 2^31 - 1, 2^32 - 1, the buffer's size). Each outcome must be a refusal or an accepted
// sample whose arrays have the arm's size; the sanitizers report any out-of-bounds access,
// overflow or leak. Prints the number of inputs and of each outcome.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "../joint_states.hpp"

using uwarm_codec::JointStateDecoder;
using uwarm_codec::JointStateOutcome;
using uwarm_codec::Refusal;

namespace {

std::map<int, long> outcomes;
long inputs = 0;

void run(JointStateDecoder& decoder, const std::string& data) {
  JointStateOutcome out;
  decoder.decode(data.data(), data.size(), out);
  ++inputs;
  ++outcomes[static_cast<int>(out.refusal)];
  if (out.refusal == Refusal::None &&
      (out.q.size() != decoder.joints() || (!out.qd.empty() && out.qd.size() != decoder.joints())
       || out.locked.size() != decoder.locked())) {
    std::fprintf(stderr, "accepted sample of the wrong size\n");
    std::abort();
  }
}

}  // namespace

int main(int argc, char** argv) {
  JointStateDecoder decoder({"shoulder", "elbow", "wrist"}, {"camera_tilt"}, 1000.0, 100.0,
                            1000);
  for (int a = 1; a < argc; ++a) {
    std::ifstream file(argv[a], std::ios::binary);
    const std::string seed((std::istreambuf_iterator<char>(file)),
                           std::istreambuf_iterator<char>());
    run(decoder, seed);
    for (std::size_t cut = 0; cut < seed.size(); ++cut) run(decoder, seed.substr(0, cut));
    for (std::size_t i = 0; i < seed.size(); ++i)
      for (unsigned char byte : {0x00, 0xff, static_cast<int>(
                                              static_cast<unsigned char>(seed[i]) + 1)}) {
        std::string mutated = seed;
        mutated[i] = static_cast<char>(byte);
        run(decoder, mutated);
      }
    const std::uint32_t lengths[] = {0u, 1u, 0x7fffffffu, 0xffffffffu,
                                     static_cast<std::uint32_t>(seed.size())};
    for (std::size_t i = 4; i + 4 <= seed.size(); i += 4)
      for (std::uint32_t length : lengths) {
        std::string mutated = seed;
        std::memcpy(&mutated[i], &length, 4);
        run(decoder, mutated);
      }
  }
  std::printf("fuzz_joint_states: %ld inputs:", inputs);
  for (const auto& [code, count] : outcomes) std::printf(" outcome %d x %ld", code, count);
  std::printf("\n");
  return inputs > 0 ? 0 : 1;
}

// Writes the seed corpus tests/fuzz/corpus/frame/: one wire frame per message type (arrays full),
// a stream of all of them, and the raw payloads. Rerun after a catalogue change:
//   g++ -std=c++17 -Ishared/include tests/fuzz/make_seeds.cpp shared/src/*.cpp -o /tmp/make_seeds
//   /tmp/make_seeds tests/fuzz/corpus/frame
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "hm/proto/frame.hpp"

using namespace hm::proto;

namespace {

std::string g_dir;
std::vector<uint8_t> g_stream;

void write_file(const std::string& name, const uint8_t* data, size_t n) {
  const std::string path = g_dir + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(data, 1, n, f) != n) {
    std::perror(path.c_str());
    return;
  }
  std::fclose(f);
}

// Fills a message with a byte pattern, then sets its counts to capacity.
template <typename M>
M patterned(uint8_t fill) {
  M m;
  std::memset(static_cast<void*>(&m), fill, sizeof m);
  return m;
}

template <typename M>
void seed(M m, uint8_t seq) {
  const char* name = msg_type_name(M::kType);
  uint8_t payload[kMaxPayloadBytes];
  size_t pn = 0;
  encode_payload(m, payload, sizeof payload, &pn);
  write_file(std::string("payload_") + name, payload, pn);
  uint8_t wire[kMaxWireFrameBytes];
  size_t wn = 0;
  encode_frame(m, seq, wire, sizeof wire, &wn);
  write_file(std::string("frame_") + name, wire, wn);
  g_stream.insert(g_stream.end(), wire, wire + wn);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
    return 2;
  }
  g_dir = argv[1];
  uint8_t seq = 0;
  Hello h = patterned<Hello>(0x21);
  h.protocol_version = kProtocolVersion;
  h.schema_hash = kSchemaHash;
  seed(h, seq++);
  seed(patterned<Telemetry>(0x00), seq++);
  SonarScan s = patterned<SonarScan>(0x11);
  s.count = SonarScan::kMaxReadings;
  seed(s, seq++);
  GridDelta d = patterned<GridDelta>(0x07);
  d.count = GridDelta::kMaxCells;
  seed(d, seq++);
  GridStrip g = patterned<GridStrip>(0x5A);
  g.axis = 1;
  g.length_cells = 223;
  seed(g, seq++);
  seed(patterned<StatusLog>(0xFF), seq++);
  seed(patterned<Ack>(0x01), seq++);
  seed(patterned<Pong>(0x80), seq++);
  seed(HelloRequest{kProtocolVersion, kSchemaHash}, seq++);
  seed(patterned<Goal>(0x7F), seq++);
  Waypoints w = patterned<Waypoints>(0x33);
  w.count = Waypoints::kMaxPoints;
  seed(w, seq++);
  seed(patterned<Velocity>(0xC0), seq++);
  seed(Mode{2}, seq++);
  seed(patterned<PoseCorrection>(0x10), seq++);
  seed(MapSnapshotRequest{1}, seq++);
  seed(StripAck{0x1234}, seq++);
  StripRestore r = patterned<StripRestore>(0xA5);
  r.axis = 0;
  r.length_cells = 17;
  seed(r, seq++);
  seed(Ping{0xDEADBEEF}, seq++);
  write_file("stream_all", g_stream.data(), g_stream.size());
  return 0;
}

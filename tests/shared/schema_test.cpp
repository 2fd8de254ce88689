// kSchemaText must describe the catalogue: every MsgType by name and number, each message's maximum
// size as the codec encodes it, and kSchemaHash must be FNV-1a of exactly that text.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "hm/proto/codec.hpp"
#include "hm/proto/messages.hpp"
#include "proto_test_support.hpp"

using namespace hm::proto;

namespace {
// FNV-1a 32 written out again for the test.
uint32_t fnv1a_reference(const std::string& s) {
  uint32_t h = 0x811C9DC5u;
  for (char ch : s) {
    h ^= static_cast<uint8_t>(ch);
    h *= 0x01000193u;
  }
  return h;
}
}  // namespace

TEST(Schema, Fnv1aKnownVectors) {
  // Published FNV-1a 32-bit test vectors.
  EXPECT_EQ(fnv1a32("", 0), 0x811C9DC5u);
  EXPECT_EQ(fnv1a32("a", 1), 0xE40C292Cu);
  EXPECT_EQ(fnv1a32("foobar", 6), 0xBF9CF968u);
}

TEST(Schema, HashIsFnvOfTheText) {
  EXPECT_EQ(kSchemaHash, fnv1a_reference(std::string(kSchemaText)));
  static_assert(kSchemaHash == fnv1a32(kSchemaText, sizeof(kSchemaText) - 1), "compile time");
}

TEST(Schema, TextNamesEveryMsgTypeWithItsNumber) {
  const std::string text(kSchemaText);
  for (MsgType t : kAllMsgTypes) {
    char entry[64];
    std::snprintf(entry, sizeof entry, "%s=0x%02X{", msg_type_name(t), static_cast<unsigned>(t));
    // At the start or right after a ';' so "Hello" does not match inside "HelloRequest".
    const std::string at_start = entry, after = std::string(";") + entry;
    EXPECT_TRUE(text.rfind(at_start, 0) == 0 || text.find(after) != std::string::npos)
        << entry << " missing from kSchemaText";
    EXPECT_TRUE(is_known_msg_type(static_cast<uint8_t>(t)));
  }
}

TEST(Schema, ParsedCatalogueMatchesCodecSizes) {
  const auto schema = hm_test::SchemaParser(kSchemaText).parse();
  ASSERT_EQ(schema.size(), kMsgTypeCount) << "one entry per message, no extras";
  for (size_t i = 0; i < schema.size(); ++i) {
    SCOPED_TRACE(schema[i].name);
    EXPECT_EQ(schema[i].type, static_cast<int>(kAllMsgTypes[i])) << "catalogue order";
    EXPECT_EQ(schema[i].name, msg_type_name(kAllMsgTypes[i]));
    EXPECT_EQ(hm_test::schema_max_bytes(schema[i].fields), max_payload_bytes(kAllMsgTypes[i]));
    EXPECT_LE(max_payload_bytes(kAllMsgTypes[i]), kMaxPayloadBytes);
  }
}

TEST(Schema, UnknownTypesAreRejected) {
  int known = 0;
  for (int raw = 0; raw < 64; ++raw) known += is_known_msg_type(static_cast<uint8_t>(raw)) ? 1 : 0;
  EXPECT_EQ(known, static_cast<int>(kMsgTypeCount));
  EXPECT_FALSE(is_known_msg_type(0));
  EXPECT_EQ(std::string(msg_type_name(static_cast<MsgType>(0x3F))), "?");
  for (MsgType t : kAllMsgTypes) {
    EXPECT_EQ(is_from_firmware(t), static_cast<uint8_t>(t) < 0x20) << msg_type_name(t);
  }
}

TEST(Schema, CheckPeerSaysWhichDiffers) {
  EXPECT_EQ(check_peer(kProtocolVersion, kSchemaHash), PeerCheck::Ok);
  EXPECT_EQ(check_peer(kProtocolVersion, kSchemaHash ^ 1u), PeerCheck::SchemaHash);
  EXPECT_EQ(check_peer(static_cast<uint16_t>(kProtocolVersion + 1), kSchemaHash),
            PeerCheck::ProtocolVersion);
  EXPECT_EQ(check_peer(static_cast<uint16_t>(kProtocolVersion + 1), 0), PeerCheck::ProtocolVersion);
}

TEST(Schema, SpecDocumentQuotesTheCurrentHash) {
  std::FILE* f = std::fopen(HM_SOURCE_DIR "/shared/README.md", "rb");
  ASSERT_NE(f, nullptr);
  std::string doc;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) doc.append(buf, n);
  std::fclose(f);
  char expect[64];
  std::snprintf(expect, sizeof expect, "kSchemaHash = 0x%08X", static_cast<unsigned>(kSchemaHash));
  EXPECT_NE(doc.find(expect), std::string::npos) << "update shared/README.md: " << expect;
  for (MsgType t : kAllMsgTypes) {
    char row[96];
    std::snprintf(row, sizeof row, "| 0x%02X | %s | %zu |", static_cast<unsigned>(t),
                  msg_type_name(t), max_payload_bytes(t));
    EXPECT_NE(doc.find(row), std::string::npos)
        << "update the message table in shared/README.md: " << row;
  }
}

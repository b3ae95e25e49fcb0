// The OSC cue reader (synthesis/osc_cues.h): every address with its defaults, explicit times,
// bundles, the three number types, and one case per bad packet, each refused with one error
// naming the address and never a crash. Packets are encoded here by hand (OSC 1.0: strings
// padded to 4 bytes, big-endian numbers), independently of oscpack.
#include "headmotion/synthesis/osc_cues.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace headmotion::synthesis {
namespace {

using OscArg = std::variant<float, double, int32_t, std::string>;

void OscPad(std::string& out, const std::string& s) {
  out += s;
  out.append(4 - s.size() % 4, '\0');
}

template <typename T>
void OscBigEndian(std::string& out, T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  for (size_t i = sizeof(T); i-- > 0;) out += static_cast<char>(bytes[i]);
}

std::string OscMessage(const std::string& address, const std::vector<OscArg>& args) {
  std::string tags = ",", data;
  for (const OscArg& a : args) {
    if (const float* f = std::get_if<float>(&a)) {
      tags += 'f';
      OscBigEndian(data, *f);
    } else if (const double* d = std::get_if<double>(&a)) {
      tags += 'd';
      OscBigEndian(data, *d);
    } else if (const int32_t* i = std::get_if<int32_t>(&a)) {
      tags += 'i';
      OscBigEndian(data, *i);
    } else {
      tags += 's';
      OscPad(data, std::get<std::string>(a));
    }
  }
  std::string out;
  OscPad(out, address);
  OscPad(out, tags);
  return out + data;
}

std::string OscBundle(const std::vector<std::string>& elements) {
  std::string out;
  OscPad(out, "#bundle");
  OscBigEndian(out, uint64_t{1});
  for (const std::string& e : elements) {
    OscBigEndian(out, static_cast<int32_t>(e.size()));
    out += e;
  }
  return out;
}

std::vector<Cue> OscParsed(const std::string& packet, double now_s = 2.0) {
  Result<std::vector<Cue>> r = ParseOscCues(packet, now_s, "osc://127.0.0.1:9001");
  EXPECT_TRUE(r.ok()) << r.error().ToString();
  return r.ok() ? *r : std::vector<Cue>{};
}

std::string OscRefused(const std::string& packet) {
  Result<std::vector<Cue>> r = ParseOscCues(packet, 2.0, "osc://127.0.0.1:9001");
  EXPECT_FALSE(r.ok());
  return r.ok() ? "" : r.error().ToString();
}

TEST(ParseOscCues, EveryAddressWithItsDefaultsTimedNow) {
  std::vector<Cue> c = OscParsed(OscMessage("/headmotion/cue/nod", {}), 3.5);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, CueKind::kNod);
  EXPECT_EQ(c[0].time_s, 3.5);
  EXPECT_EQ(c[0].strength, 1.0);
  EXPECT_EQ(c[0].duration_s, 0.0);
  EXPECT_EQ(c[0].where, "/headmotion/cue/nod");

  c = OscParsed(OscMessage("/headmotion/cue/shake", {0.5f, 1.25f}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, CueKind::kShake);
  EXPECT_EQ(c[0].strength, 0.5);
  EXPECT_EQ(c[0].duration_s, 1.25);

  c = OscParsed(OscMessage("/headmotion/cue/tilt", {int32_t{2}}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, CueKind::kTilt);
  EXPECT_EQ(c[0].strength, 2.0);

  c = OscParsed(OscMessage("/headmotion/cue/still", {1.5f}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, CueKind::kStill);
  EXPECT_EQ(c[0].duration_s, 1.5);
  EXPECT_EQ(c[0].strength, 1.0);

  c = OscParsed(OscMessage("/headmotion/cue/look_at", {-25.0f, 5.0, 0.8f, 0.5f}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, CueKind::kLookAt);
  EXPECT_EQ(c[0].yaw_deg, -25.0);
  EXPECT_EQ(c[0].pitch_deg, 5.0);
  EXPECT_FLOAT_EQ(c[0].duration_s, 0.8);
  EXPECT_EQ(c[0].strength, 0.5);
}

TEST(ParseOscCues, AtTakesTheTimeFirst) {
  std::vector<Cue> c = OscParsed(OscMessage("/headmotion/cue/nod/at", {5.0, 1.5f}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].time_s, 5.0);
  EXPECT_EQ(c[0].strength, 1.5);
  c = OscParsed(OscMessage("/headmotion/cue/look_at/at", {7.25f, 10.0f, 0.0f}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].time_s, 7.25);
  EXPECT_EQ(c[0].yaw_deg, 10.0);
  EXPECT_EQ(c[0].where, "/headmotion/cue/look_at/at");
}

TEST(ParseOscCues, BundlesGiveTheirMessagesInOrder) {
  const std::string inner = OscBundle({OscMessage("/headmotion/cue/tilt/at", {9.0f})});
  std::vector<Cue> c = OscParsed(OscBundle({OscMessage("/headmotion/cue/nod/at", {4.0f}),
                                            OscMessage("/headmotion/cue/shake", {}), inner}));
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].kind, CueKind::kNod);
  EXPECT_EQ(c[1].kind, CueKind::kShake);
  EXPECT_EQ(c[1].time_s, 2.0);
  EXPECT_EQ(c[2].kind, CueKind::kTilt);
  EXPECT_EQ(c[2].time_s, 9.0);
  EXPECT_TRUE(OscParsed(OscBundle({})).empty());
}

TEST(ParseOscCues, BadPacketsAreRefusedWithOneErrorNamingTheAddress) {
  struct Case {
    std::string packet;
    std::string expect;
  };
  const std::string nod = OscMessage("/headmotion/cue/nod", {1.0f});
  std::string truncated_bundle = OscBundle({nod});
  truncated_bundle.resize(truncated_bundle.size() - 4);
  std::string oversized = OscBundle({nod});
  oversized[19] = 100;  // The element's size now runs past the end.
  std::string negative = OscBundle({nod});
  for (int i = 16; i < 20; ++i) negative[i] = static_cast<char>(0xff);  // Size -1...
  negative[19] = static_cast<char>(0xfc);                               // ...-4: loops oscpack.
  std::string nested = OscMessage("/headmotion/cue/nod", {});
  for (int i = 0; i < 12; ++i) nested = OscBundle({nested});
  const Case cases[] = {
      {"", "not an OSC packet (0 bytes"},
      {"abc", "not an OSC packet (3 bytes"},
      {std::string("/hea"), "not an OSC packet"},
      {OscMessage("/headmotion/cue/wave", {}), "/headmotion/cue/wave: unknown address"},
      {OscMessage("/avatar/parameters/x", {1.0f}), "/avatar/parameters/x: unknown address"},
      {OscMessage("/headmotion/cue/nod", {std::string("big")}),
       "/headmotion/cue/nod: argument 1 must be a number (f, d or i), not 's'"},
      {OscMessage("/headmotion/cue/nod", {1.0f, 0.5f, 3.0f}),
       "/headmotion/cue/nod: 3 arguments; expected /headmotion/cue/nod [strength [duration_s]]"},
      {OscMessage("/headmotion/cue/still", {}),
       "/headmotion/cue/still: 0 arguments; expected /headmotion/cue/still duration_s "
       "[strength]"},
      {OscMessage("/headmotion/cue/look_at", {10.0f}), "1 argument; expected"},
      {OscMessage("/headmotion/cue/nod/at", {}), "expected /headmotion/cue/nod/at time_s"},
      {OscMessage("/headmotion/cue/nod", {7.0f}), "strength 7 outside [0, 3] for nod"},
      {OscMessage("/headmotion/cue/look_at", {90.0f, 0.0f}), "look_at angle 90 outside [-60, 60]"},
      {OscMessage("/headmotion/cue/still", {0.0f}), "a still cue needs a duration_s above 0"},
      {OscMessage("/headmotion/cue/shake", {1.0f, 20.0f}), "duration_s 20 outside [0, 10] s"},
      {OscMessage("/headmotion/cue/nod", {std::numeric_limits<float>::quiet_NaN()}),
       "argument 1 (strength) must be finite"},
      {OscMessage("/headmotion/cue/nod/at", {std::numeric_limits<double>::infinity()}),
       "argument 1 (time_s) must be finite"},
      {OscBundle({nod, OscMessage("/headmotion/cue/blink", {})}), "/headmotion/cue/blink: unknown"},
      {truncated_bundle, "not an OSC packet"},
      {oversized, "not an OSC packet"},
      {negative, "not an OSC packet: a bundle element of 4294967292 bytes"},
      {nested, "bundles nested deeper than 8"},
  };
  for (const Case& c : cases) {
    const std::string error = OscRefused(c.packet);
    EXPECT_NE(error.find("osc://127.0.0.1:9001: "), std::string::npos) << error;
    EXPECT_NE(error.find(c.expect), std::string::npos) << c.expect << " | " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  // Every prefix of a good packet, and every byte of it changed, either parses or is refused.
  const std::string good =
      OscBundle({nod, OscMessage("/headmotion/cue/look_at/at", {3.0, 1.0f, 2.0f})});
  for (size_t n = 0; n <= good.size(); ++n) (void)ParseOscCues(good.substr(0, n), 0.0, "x");
  for (size_t i = 0; i < good.size(); ++i) {
    for (int v : {0, 0x7f, 0xff}) {
      std::string bad = good;
      bad[i] = static_cast<char>(v);
      (void)ParseOscCues(bad, 0.0, "x");
    }
  }
}

}  // namespace
}  // namespace headmotion::synthesis

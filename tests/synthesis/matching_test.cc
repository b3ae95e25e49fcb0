// Matching (synthesis/matching.h): stage one (nearest phrases) and stage two (segment
// candidates) on a synthetic database whose own speech is the input.
#include "headmotion/synthesis/matching.h"

#include <gtest/gtest.h>

#include <vector>

#include "synthesis/synthetic_input.h"

namespace headmotion::synthesis {
namespace {

// --- Matching -----------------------------------------------------------------------------

TEST(Matching, StageOneKeepsTheNearestPhrasesInOrder) {
  const database::Database& db = SyntheticDb();
  const prosody::PhraseFeatures z = db.normalized_phrase_features(3);
  MatchParams p;
  p.phrases = 5;
  const std::vector<PhraseMatch> near = NearestPhrases(db, z, p);
  ASSERT_EQ(near.size(), 5u);
  EXPECT_DOUBLE_EQ(near[0].distance, 0.0);
  for (size_t i = 1; i < near.size(); ++i) EXPECT_LE(near[i - 1].distance, near[i].distance);
  p.phrases = 0;
  EXPECT_EQ(NearestPhrases(db, z, p).size(), db.phrase_count());
}

TEST(Matching, StageTwoFindsTheRecordedSegmentForItsOwnSpeech) {
  const database::Database& db = SyntheticDb();
  const InputAnalysis in = SelfInput();
  SynthesisParams params;
  ASSERT_EQ(in.segmentation.segments().size(), static_cast<size_t>(db.take(0).segment_count));
  for (size_t p = 0; p < in.segmentation.phrases().size(); ++p) {
    const std::vector<PhraseMatch> near = NearestPhrases(db, in.phrase_features[p], params.match);
    const auto lists = MatchSegments(db, in, p, near, params);
    const prosody::Phrase& ph = in.segmentation.phrases()[p];
    ASSERT_EQ(lists.size(), static_cast<size_t>(ph.segment_count));
    for (size_t k = 0; k < lists.size(); ++k) {
      ASSERT_FALSE(lists[k].empty());
      EXPECT_LE(lists[k].size(), static_cast<size_t>(params.match.candidates));
      for (size_t i = 1; i < lists[k].size(); ++i)
        EXPECT_LE(lists[k][i - 1].cost, lists[k][i].cost);
      // The best is the same recorded segment (or its mirror image): zero cost.
      EXPECT_NEAR(lists[k][0].cost, 0.0, 1e-5);
      const database::SegmentRecord rec = db.segment(static_cast<size_t>(lists[k][0].segment));
      EXPECT_EQ(db.take(static_cast<size_t>(rec.take)).source_id, "alpha");
      EXPECT_EQ(rec.begin,
                in.segmentation.segments()[static_cast<size_t>(ph.first_segment) + k].begin);
    }
  }
}

}  // namespace
}  // namespace headmotion::synthesis

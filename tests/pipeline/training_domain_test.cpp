// The training domain in initial-speed bands: band edges, the record's JSON, and which
// bands a report calls under-represented, checked on hand-made counts.
#include "pipeline/training_domain.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace {

using namespace prime::pipeline;
using nlohmann::json;

TEST(SpeedBands, EachEdgeOpensTheNextBand) {
  EXPECT_EQ(speed_band(0.0), 0u);
  EXPECT_EQ(speed_band(2.999), 0u);
  EXPECT_EQ(speed_band(3.0), 1u);
  EXPECT_EQ(speed_band(9.99), 2u);
  EXPECT_EQ(speed_band(10.0), 3u);
  EXPECT_EQ(speed_band(20.0), 4u);
  EXPECT_EQ(speed_band(45.0), 4u);
  EXPECT_EQ(speed_band_label(0), "0-3 m/s");
  EXPECT_EQ(speed_band_label(2), "6-10 m/s");
  EXPECT_EQ(speed_band_label(4), "20+ m/s");
  EXPECT_THROW(speed_band_label(kSpeedBands), std::out_of_range);
}

TEST(SpeedBands, CountsRoundTripThroughJsonAndABadRecordIsNamed) {
  const SpeedBandCounts counts{11, 12, 40, 400, 68};
  const json j = speed_band_counts_json(counts);
  EXPECT_EQ(j.at("3-6 m/s").get<std::size_t>(), 12u);
  EXPECT_EQ(speed_band_counts_from_json(j, "model.pt"), counts);
  json missing = j;
  missing.erase("6-10 m/s");
  try {
    speed_band_counts_from_json(missing, "model.pt");
    FAIL() << "a record without a band was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("model.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("6-10 m/s"), std::string::npos) << e.what();
  }
  json negative = j;
  negative["0-3 m/s"] = -1;
  EXPECT_THROW(speed_band_counts_from_json(negative, "model.pt"), std::invalid_argument);
  EXPECT_THROW(speed_band_counts_from_json(json::array(), "model.pt"), std::invalid_argument);
}

TEST(TrainingDomain, ABandIsUnderRepresentedWhereManyScoredSamplesMeetFewTrainingOnes) {
  // Training: 500 standing, 50 crawling, 300 urban, 3000 arterial, 100 freeway. Scored: 60
  // standing, 30 crawling, 10 urban (exactly the 10 % share), none faster.
  const json c = compare_speed_bands({500, 50, 300, 3000, 100}, {60, 30, 10, 0, 0});
  EXPECT_EQ(c["training_samples"], 3950);
  EXPECT_EQ(c["scored_samples"], 100);
  ASSERT_EQ(c["bands"].size(), kSpeedBands);
  EXPECT_FALSE(c["bands"][0]["under_represented"]);  // 60 % of the scored, but 500 trained on
  EXPECT_TRUE(c["bands"][1]["under_represented"]);   // 30 % of the scored, 50 trained on
  EXPECT_FALSE(c["bands"][2]["under_represented"]);  // 10 %, 300 trained on
  EXPECT_FALSE(c["bands"][3]["under_represented"]);  // none scored
  EXPECT_DOUBLE_EQ(c["bands"][1]["scored_share"].get<double>(), 0.30);
  EXPECT_DOUBLE_EQ(c["bands"][1]["training_share"].get<double>(), 50.0 / 3950.0);
  ASSERT_TRUE(c["warning"].is_string());
  const std::string warning = c["warning"];
  EXPECT_NE(warning.find("3-6 m/s holds 30 % of the scored samples but only 50"), std::string::npos) << warning;
  EXPECT_EQ(warning.find("0-3 m/s"), std::string::npos) << warning;

  // A band too small among the scored samples is no reason to warn, however rare in training.
  EXPECT_TRUE(compare_speed_bands({0, 500, 500, 500, 500}, {9, 91, 0, 0, 0})["warning"].is_null());
  // A band the training set lacks altogether is under-represented once it matters.
  EXPECT_TRUE(compare_speed_bands({0, 500, 500, 500, 500}, {10, 90, 0, 0, 0})["bands"][0]["under_represented"]);
  // Nothing scored: nothing to warn about.
  EXPECT_TRUE(compare_speed_bands({1, 1, 1, 1, 1}, {0, 0, 0, 0, 0})["warning"].is_null());
}

}  // namespace

namespace {

// A run's header records its model's training counts; its summary, the scored samples' bands.
TEST(TrainingDomain, ARunsHeaderAndSummaryGiveItsTrainingDomainOrSayWhyNot) {
  // As read from a shard's header line (counts parse as unsigned, as a written file gives them).
  const json header = json::parse(R"({"training_speed_bands": {"from": "recorded in m.pt", "speed_bands":
      {"0-3 m/s": 1, "3-6 m/s": 0, "6-10 m/s": 0, "10-20 m/s": 150, "20+ m/s": 0}}})");
  const json summary = json::parse(R"({"by_speed": {"0-3 m/s": {"samples": 5}, "10-20 m/s": {"samples": 5}}})");
  const json d = run_training_domain(header, summary);
  EXPECT_EQ(d.at("from"), "recorded in m.pt");
  EXPECT_EQ(d.at("training_samples"), 151);
  EXPECT_EQ(d.at("scored_samples"), 10);
  ASSERT_EQ(d.at("bands").size(), kSpeedBands);
  EXPECT_TRUE(d["bands"][0].at("under_represented").get<bool>());   // half the scored, 1 trained
  EXPECT_FALSE(d["bands"][3].at("under_represented").get<bool>());  // 150 trained, at least 100
  EXPECT_TRUE(d.at("warning").is_string());
  // No header (a --per-sample file), or one without counts: the reason, as the header gives it.
  EXPECT_EQ(run_training_domain(json(nullptr), summary).at("unknown"), "not recorded in this run");
  const json why = {{"training_speed_bands", {{"unknown", "none of its training scenes is in --data"}}}};
  EXPECT_EQ(run_training_domain(why, summary).at("unknown"), "none of its training scenes is in --data");
  // A damaged header is named.
  json bad = header;
  bad["training_speed_bands"]["speed_bands"].erase("3-6 m/s");
  try {
    run_training_domain(bad, summary);
    ADD_FAILURE() << "a header without the 3-6 m/s count was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run training_speed_bands"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3-6 m/s"), std::string::npos) << e.what();
  }
}

}  // namespace

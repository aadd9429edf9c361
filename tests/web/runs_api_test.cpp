// The /api/runs routes on a run made from the committed samples in three shards (written as
// `prime eval --shard I/3 --out DIR` writes them): the list, the table sorted by a metric with
// the file's numbers exactly, each filter keeping exactly the samples that meet it, the
// histogram counting every sample once, the comparison of two runs, and 400s naming the
// field for bad query values. Engine headers first: web_client.h pulls in httplib.
#include "cli/cli_runner.h"
#include "pipeline/run_records_fixture.h"
#include "support/test_support.h"
#include "web/web_client.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace prime;
using prime::web::testing::TestServer;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples";
constexpr std::size_t kRunSamples = 15;

struct Fixture {
  prime::testing::MadeRun base, other;
  std::unique_ptr<TestServer> server;
  fs::path root;
  Fixture() = default;
  Fixture(Fixture&& moved) noexcept
      : base(std::move(moved.base)), other(std::move(moved.other)), server(std::move(moved.server)),
        root(std::exchange(moved.root, {})) {}
  ~Fixture() {
    server.reset();
    std::error_code ec;
    if (!root.empty()) fs::remove_all(root, ec);
  }
};

// Two runs on the same samples: the defaults, and fewer lateral offsets (other candidates
// for the ranker, the same constant velocity).
Fixture& fixture() {
  static Fixture f = [] {
    Fixture out;
    // One folder per process: ctest runs each test of this file in a process of its own, in
    // parallel, and each builds the fixture.
    const fs::path root = prime::testing::scratch_dir("runs_api-" + std::to_string(::getpid()));
    out.root = root;
    out.base = prime::testing::make_shard_run(root / "base", kSamples, kRunSamples);
    ParamSet fewer = default_params();
    fewer.set("sampling.offset_count", 3);
    out.other = prime::testing::make_shard_run(root / "fewer_offsets", kSamples, kRunSamples, fewer);
    auto options = prime::web::testing::test_options();
    options.runs = std::make_shared<const prime::web::RunIndex>(
        prime::web::RunOptions{{(root / "base").string(), (root / "fewer_offsets").string()}, kSamples, ""}, default_params());
    out.server = std::make_unique<TestServer>(options);
    return out;
  }();
  return f;
}

const json* record_at(const std::vector<json>& records, const json& row) {
  for (const auto& r : records)
    if (r["scene"] == row["scene"] && r["target"] == row["target"] && r["t0"] == row["t0"]) return &r;
  return nullptr;
}

TEST(RunsApi, ListsEachRunWithItsMetadata) {
  const auto reply = fixture().server->get("/api/runs");
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json runs = reply.json();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0]["id"], "base");
  EXPECT_EQ(runs[0]["samples"], kRunSamples);
  EXPECT_EQ(runs[0]["methods"], json({"cv", "ranker"}));
  EXPECT_EQ(runs[0]["data"], kSamples);
  EXPECT_EQ(runs[0]["source"], "shards");
  EXPECT_EQ(runs[0]["files"].size(), 3u);
  EXPECT_EQ(runs[0]["params"], json::object());  // every tunable at its default
  EXPECT_EQ(runs[1]["params"], json({{"sampling.offset_count", 3.0}}));
  const json one = fixture().server->get("/api/runs/base").json();
  EXPECT_EQ(one["summary"], pipeline::summarize_records(fixture().base.records, {"cv", "ranker"}));
  // Its header records no model's training samples (no model ran): the detail says so.
  EXPECT_EQ(one["training_domain"], json({{"unknown", "not recorded in this run"}}));
}

TEST(RunsApi, SortedByAMetricTheTableHoldsTheFilesNumbers) {
  const auto& records = fixture().base.records;
  std::vector<double> expected;
  for (const auto& r : records) expected.push_back(r["methods"]["ranker"]["minFDE6"].get<double>());
  std::sort(expected.rbegin(), expected.rend());
  json rows = json::array();
  for (std::size_t offset = 0; offset < kRunSamples; offset += 4) {  // paged
    const json page =
        fixture().server->get("/api/runs/base/samples?method=ranker&sort=minFDE6&order=desc&limit=4&offset=" + std::to_string(offset)).json();
    EXPECT_EQ(page["total"], kRunSamples);
    for (const auto& r : page["rows"]) rows.push_back(r);
  }
  ASSERT_EQ(rows.size(), kRunSamples);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i]["metrics"]["ranker"]["minFDE6"].get<double>(), expected[i]) << "row " << i;
    const json* rec = record_at(records, rows[i]);
    ASSERT_NE(rec, nullptr);
    for (const std::string m : {"cv", "ranker"})
      for (const auto& [name, value] : (*rec)["methods"][m].items()) EXPECT_EQ(rows[i]["metrics"][m][name], value) << m << "." << name;
    EXPECT_EQ(rows[i]["oracle_fde"], (*rec)["oracle_fde"]);
  }
}

TEST(RunsApi, EachFilterKeepsExactlyTheSamplesThatMeetIt) {
  const auto& records = fixture().base.records;
  const auto count = [&](const std::function<bool(const json&)>& keep) {
    return static_cast<std::size_t>(std::count_if(records.begin(), records.end(), keep));
  };
  const auto total = [&](const std::string& query) {
    const auto reply = fixture().server->get("/api/runs/base/samples?method=ranker&limit=1&" + query);
    EXPECT_EQ(reply.status, 200) << query << ": " << reply.body;
    return reply.json()["total"].get<std::size_t>();
  };
  EXPECT_EQ(total("missed=yes"), count([](const json& r) { return r["methods"]["ranker"]["MR6"].get<bool>(); }));
  EXPECT_EQ(total("missed=no"), count([](const json& r) { return !r["methods"]["ranker"]["MR6"].get<bool>(); }));
  EXPECT_EQ(total("oracle_missed=yes"), count([](const json& r) { return r["oracle_miss"].get<bool>(); }));
  EXPECT_EQ(total("source=synthetic"), count([](const json& r) { return r["source"] == "synthetic"; }));
  EXPECT_EQ(total("source=real"), count([](const json& r) { return r["source"] == "real"; }));
  EXPECT_EQ(total("fallback=yes"), count([](const json& r) {
              const auto& f = r["fallbacks"];
              return std::find(f.begin(), f.end(), "ranker") != f.end();
            }));
  const std::string scene = records[0]["scene"];
  EXPECT_EQ(total("filter=" + scene.substr(0, 8)),
            count([&](const json& r) { return r["scene"].get<std::string>().find(scene.substr(0, 8)) != std::string::npos; }));
  for (const double margin : {0.0, 1.0}) {
    const std::size_t worse = count([&](const json& r) {
      return r["methods"]["ranker"]["minFDE6"].get<double>() > r["methods"]["cv"]["minFDE6"].get<double>() + margin;
    });
    EXPECT_EQ(total("worse_than=cv&margin=" + std::to_string(margin)), worse) << "margin " << margin;
  }
  const std::size_t cv_worse = count([](const json& r) {
    return r["methods"]["cv"]["minFDE6"].get<double>() > r["methods"]["ranker"]["minFDE6"].get<double>();
  });
  EXPECT_GT(cv_worse, 0u);  // the filter is checked on a case it keeps
  const json page = fixture().server->get("/api/runs/base/samples?method=cv&worse_than=ranker&limit=1000").json();
  EXPECT_EQ(page["total"], cv_worse);
}

TEST(RunsApi, TheHistogramCountsEverySampleOncePerMethod) {
  const json h = fixture().server->get("/api/runs/base/histogram?metric=minFDE6&bins=7").json();
  EXPECT_EQ(h["edges"].size(), 8u);
  double max = 0;
  for (const auto& r : fixture().base.records)
    for (const std::string m : {"cv", "ranker"}) max = std::max(max, r["methods"][m]["minFDE6"].get<double>());
  EXPECT_EQ(h["max"].get<double>(), max);
  for (const std::string m : {"cv", "ranker"}) {
    std::size_t sum = 0;
    for (const auto& c : h["methods"][m]["counts"]) sum += c.get<std::size_t>();
    EXPECT_EQ(sum, kRunSamples) << m;
  }
}

TEST(RunsApi, TwoRunsComparedSampleBySample) {
  const json c = fixture().server->get("/api/runs/base/compare/fewer_offsets?method=ranker&show=worse&limit=1000").json();
  EXPECT_EQ(c["common"], kRunSamples);
  EXPECT_EQ(c["worse"].get<std::size_t>() + c["better"].get<std::size_t>() + c["same"].get<std::size_t>(), kRunSamples);
  std::size_t worse = 0;
  for (std::size_t i = 0; i < kRunSamples; ++i)
    worse += fixture().other.records[i]["methods"]["ranker"]["minFDE6"].get<double>() >
             fixture().base.records[i]["methods"]["ranker"]["minFDE6"].get<double>();
  EXPECT_EQ(c["worse"], worse);
  EXPECT_GT(c["worse"].get<std::size_t>() + c["better"].get<std::size_t>(), 0u);  // the offsets changed some samples
  ASSERT_EQ(c["rows"].size(), worse);
  for (const auto& r : c["rows"]) EXPECT_GT(r["delta"].get<double>(), 0.0);
  // Constant velocity does not depend on the generator's offsets: nothing changes.
  const json cv = fixture().server->get("/api/runs/base/compare/fewer_offsets?method=cv").json();
  EXPECT_EQ(cv["same"], kRunSamples);
}

TEST(RunsApi, OneSampleGivesItsRowAndWholeRecord) {
  const json& rec = fixture().base.records[3];
  const json s = fixture()
                     .server
                     ->get("/api/runs/base/sample?scene=" + rec["scene"].get<std::string>() + "&target=" + rec["target"].get<std::string>() +
                           "&t0=" + std::to_string(rec["t0"].get<std::size_t>()))
                     .json();
  EXPECT_EQ(s["record"], rec);
  EXPECT_EQ(s["forecast"], nullptr);  // an eval run stores metrics, not trajectories
  const auto missing = fixture().server->get("/api/runs/base/sample?scene=nope&target=1&t0=3");
  EXPECT_EQ(missing.status, 404);
}

TEST(RunsApi, BadQueryValuesAre400sNamingTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"/api/runs/base/samples?limit=100000", "limit"},     {"/api/runs/base/samples?limit=0", "limit"},
      {"/api/runs/base/samples?offset=-1", "offset"},       {"/api/runs/base/samples?sort=nope", "sort"},
      {"/api/runs/base/samples?order=up", "order"},         {"/api/runs/base/samples?method=prime", "method"},
      {"/api/runs/base/samples?missed=maybe", "missed"},    {"/api/runs/base/samples?worse_than=x", "worse_than"},
      {"/api/runs/base/samples?margin=1", "margin"},        {"/api/runs/base/samples?worse_than=cv&margin=abc", "margin"},
      {"/api/runs/base/samples?colour=red", "colour"},      {"/api/runs/base/histogram?bins=0", "bins"},
      {"/api/runs/base/histogram?metric=speed", "metric"},  {"/api/runs/base/histogram?min=5&max=1", "max"},
      {"/api/runs/base/compare/fewer_offsets?show=x", "show"}, {"/api/runs/base/sample?scene=a&target=b", "t0"},
  };
  for (const auto& [path, field] : cases) {
    const auto reply = fixture().server->get(path);
    EXPECT_EQ(reply.status, 400) << path << ": " << reply.body;
    EXPECT_EQ(reply.json()["field"], field) << path;
  }
  const auto unknown = fixture().server->get("/api/runs/none/samples");
  EXPECT_EQ(unknown.status, 404);
  EXPECT_EQ(unknown.json()["field"], "run");
}

TEST(RunsApi, AServerWithoutRunsListsNone) {
  TestServer plain;
  const auto reply = plain.get("/api/runs");
  ASSERT_EQ(reply.status, 200);
  EXPECT_EQ(reply.json(), json::array());
}

TEST(RunsApi, AFolderWithAMissingShardStopsTheServerFromStarting) {
  const fs::path root = prime::testing::scratch_dir("runs_api_missing");
  prime::testing::make_shard_run(root, kSamples, 6);
  fs::remove(root / "eval-shard-0-of-3.jsonl");
  try {
    prime::web::RunIndex index({{root.string()}, kSamples, ""}, default_params());
    FAIL() << "a run with a missing shard was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("shard 0 of 3 is missing"), std::string::npos) << e.what();
  }
}

TEST(RunsApi, PrimeServeRefusesAFolderWithAMissingShardNamingIt) {
  const fs::path root = prime::testing::scratch_dir("runs_api_serve_missing");
  prime::testing::make_shard_run(root, kSamples, 6);
  fs::remove(root / "eval-shard-2-of-3.jsonl");
  // A port held by this test: were the runs not checked, serve would stop at binding it
  // instead of serving until the test times out.
  const int held = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(held, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(held, 1), 0);
  socklen_t length = sizeof address;
  ::getsockname(held, reinterpret_cast<sockaddr*>(&address), &length);
  const auto r = prime::testing::run_prime("serve --port " + std::to_string(ntohs(address.sin_port)) + " --data " + kSamples +
                                           " --runs " + root.string());
  ::close(held);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("shard 2 of 3 is missing"), std::string::npos) << r.err;
}

}  // namespace

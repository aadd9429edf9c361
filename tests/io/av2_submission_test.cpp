#include "io/av2_submission.h"
#include "io/parquet/parquet_file.h"
#include "io/parquet/parquet_writer.h"
#include "io/read_error.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>

namespace prime::io {
namespace {

namespace fs = std::filesystem;
using parquet::ColumnToWrite;
using parquet::ListColumn;
using parquet::ParquetFile;
using parquet::PhysicalType;
using parquet::Repetition;

// Two scenarios, two and one tracks, six modes of 60 steps each. Coordinates span the
// awkward doubles (negative zero, subnormals, huge and tiny magnitudes) so a lossy path
// anywhere shows; probabilities are not round numbers.
std::vector<SubmissionForecast> sample_submission() {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> metres(-5000.0, 5000.0);
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"0a1e6f0a-1817-4a98-b02e-db8c9327d151", "138951"},
      {"0a1e6f0a-1817-4a98-b02e-db8c9327d151", "AV"},
      {"ffd0c5b4-7f2e-4c1d-9d39-0b8a3f6c2e11", "77"}};
  std::vector<SubmissionForecast> out;
  for (const auto& [scenario, track] : keys) {
    SubmissionForecast f;
    f.scenario_id = scenario;
    f.track_id = track;
    double total = 0;
    for (int k = 0; k < 6; ++k) {
      Polyline line;
      for (int t = 0; t < 60; ++t) line.emplace_back(metres(random), metres(random));
      f.trajectories.push_back(std::move(line));
      f.probabilities.push_back(1.0 / (k + 1.7));
      total += f.probabilities.back();
    }
    for (double& p : f.probabilities) p /= total;
    out.push_back(std::move(f));
  }
  Polyline& odd = out[0].trajectories[2];
  odd[0] = Vec2(-0.0, std::numeric_limits<double>::denorm_min());
  odd[1] = Vec2(std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest());
  odd[2] = Vec2(1e-300, 0.1 + 0.2);
  return out;
}

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

void expect_same_submission(const std::vector<SubmissionForecast>& got,
                            const std::vector<SubmissionForecast>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("forecast " + std::to_string(i));
    EXPECT_EQ(got[i].scenario_id, want[i].scenario_id);
    EXPECT_EQ(got[i].track_id, want[i].track_id);
    ASSERT_EQ(got[i].trajectories.size(), want[i].trajectories.size());
    ASSERT_EQ(got[i].probabilities.size(), want[i].probabilities.size());
    for (std::size_t k = 0; k < want[i].trajectories.size(); ++k) {
      EXPECT_EQ(bits(got[i].probabilities[k]), bits(want[i].probabilities[k])) << "mode " << k;
      const Polyline& a = got[i].trajectories[k];
      const Polyline& b = want[i].trajectories[k];
      ASSERT_EQ(a.size(), b.size()) << "mode " << k;
      std::size_t differing = 0;
      for (std::size_t t = 0; t < b.size(); ++t)
        differing += bits(a[t].x()) != bits(b[t].x()) || bits(a[t].y()) != bits(b[t].y());
      EXPECT_EQ(differing, 0u) << "mode " << k;
    }
  }
}

template <class F>
std::string read_error_of(F&& action) {
  try {
    action();
  } catch (const ReadError& e) {
    return e.what();
  }
  return "no error";
}

// A submission-shaped table written column by column, to build files the submission
// writer would refuse (other writers may produce them).
struct RawSubmission {
  std::vector<std::string> scenario_ids, track_ids;
  std::vector<double> probabilities;
  std::vector<std::vector<double>> xs, ys;
};

ColumnToWrite raw_list(const std::string& name, const std::vector<std::vector<double>>& rows) {
  ColumnToWrite c;
  ListColumn l;
  l.name = name;
  l.type = PhysicalType::Double;
  std::vector<double> values;
  for (const auto& row : rows) {
    values.insert(values.end(), row.begin(), row.end());
    l.offsets.push_back(values.size());
  }
  l.values = std::move(values);
  c.list = std::move(l);
  c.optional = true;
  c.element_optional = true;
  return c;
}

std::vector<ColumnToWrite> raw_columns(const RawSubmission& raw) {
  std::vector<ColumnToWrite> columns(3);
  columns[0].column.name = "scenario_id";
  columns[0].column.type = PhysicalType::ByteArray;
  columns[0].column.values = raw.scenario_ids;
  columns[1].column.name = "track_id";
  columns[1].column.type = PhysicalType::ByteArray;
  columns[1].column.values = raw.track_ids;
  columns[2].column.name = "probability";
  columns[2].column.type = PhysicalType::Double;
  columns[2].column.values = raw.probabilities;
  columns.push_back(raw_list("predicted_trajectory_x", raw.xs));
  columns.push_back(raw_list("predicted_trajectory_y", raw.ys));
  return columns;
}

RawSubmission small_raw() {
  RawSubmission raw;
  for (int row = 0; row < 4; ++row) {
    raw.scenario_ids.push_back("s" + std::to_string(row / 2));
    raw.track_ids.push_back("t");
    raw.probabilities.push_back(0.5);
    raw.xs.push_back({1.0 * row, 2.0, 3.0});
    raw.ys.push_back({-1.0, -2.0, -3.0 * row});
  }
  return raw;
}

fs::path write_raw(const std::string& dir, const std::string& name,
                   const std::vector<ColumnToWrite>& columns) {
  const fs::path path = prime::testing::scratch_dir(dir) / name;
  prime::testing::write_file(path, parquet::write_parquet(columns));
  return path;
}

TEST(Av2Submission, RoundTripIsBitIdenticalAndKeepsTheGrouping) {
  const std::vector<SubmissionForecast> submission = sample_submission();
  const fs::path path = prime::testing::scratch_dir("av2_submission") / "submission.parquet";
  write_av2_submission_file(path.string(), submission);
  const std::vector<SubmissionForecast> back = read_av2_submission(path.string());
  expect_same_submission(back, submission);
  EXPECT_TRUE(av2_submission_problems(back).empty());
  // The bytes are a pure function of the forecasts.
  EXPECT_EQ(prime::testing::read_file(path), write_av2_submission(submission));
}

TEST(Av2Submission, FileHasTheAv2SchemaWithAThreeLevelList) {
  const std::vector<SubmissionForecast> submission = sample_submission();
  const ParquetFile file = ParquetFile::parse("submission.parquet", write_av2_submission(submission));
  EXPECT_EQ(file.num_rows(), 18);  // one row per (scenario, track, mode)
  std::vector<std::string> names;
  for (const auto& c : file.columns()) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"scenario_id", "track_id", "probability",
                                             "predicted_trajectory_x", "predicted_trajectory_y"}));
  EXPECT_EQ(file.columns()[0].type, PhysicalType::ByteArray);
  EXPECT_EQ(file.columns()[0].logical_type, parquet::kLogicalString);
  EXPECT_EQ(file.columns()[2].type, PhysicalType::Double);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_FALSE(file.columns()[c].list);
    EXPECT_EQ(file.columns()[c].repetition, Repetition::Optional);  // as pandas' nullable columns
  }

  // root, three leaves, then group / repeated group / leaf for each trajectory column.
  const auto& schema = file.schema();
  ASSERT_EQ(schema.size(), 10u);
  EXPECT_EQ(schema[0].num_children, 5);
  for (const std::size_t at : {4u, 7u}) {
    const parquet::SchemaNode& group = schema[at];
    EXPECT_EQ(group.name, at == 4 ? "predicted_trajectory_x" : "predicted_trajectory_y");
    EXPECT_TRUE(group.is_group());
    EXPECT_EQ(group.repetition, Repetition::Optional);
    EXPECT_EQ(group.converted_type, parquet::kConvertedList);
    EXPECT_EQ(group.logical_type, parquet::kLogicalList);
    EXPECT_EQ(group.num_children, 1);
    EXPECT_EQ(schema[at + 1].name, "list");
    EXPECT_EQ(schema[at + 1].repetition, Repetition::Repeated);
    EXPECT_EQ(schema[at + 1].num_children, 1);
    EXPECT_EQ(schema[at + 2].name, "element");
    EXPECT_EQ(schema[at + 2].repetition, Repetition::Optional);
    EXPECT_EQ(schema[at + 2].type, PhysicalType::Double);
  }
  const parquet::ColumnInfo& x = file.columns()[3];
  EXPECT_TRUE(x.list);
  EXPECT_EQ(x.path, (std::vector<std::string>{"predicted_trajectory_x", "list", "element"}));
  EXPECT_EQ(x.max_repetition_level, 1);
  EXPECT_EQ(x.max_definition_level, 3);
  EXPECT_EQ(file.row_groups()[0].columns[3].num_values, 18 * 60);

  const ListColumn ys = file.read_list_column("predicted_trajectory_y");
  ASSERT_EQ(ys.size(), 18u);
  for (std::size_t row = 0; row < ys.size(); ++row) EXPECT_EQ(ys.length(row), 60u);
  EXPECT_EQ(bits(ys.as<double>()[60 * 7 + 5]), bits(submission[1].trajectories[1][5].y()));
}

TEST(Av2Submission, RowsOfOneTrackAreGroupedInFileOrder) {
  // Rows A0, B0, A1, C0, B1: forecasts A (2 modes), B (2), C (1), modes in row order.
  std::vector<SubmissionForecast> rows;
  const auto row = [](const std::string& scenario, const std::string& track, double p, double x) {
    SubmissionForecast f;
    f.scenario_id = scenario;
    f.track_id = track;
    f.trajectories.push_back(Polyline{Vec2(x, 0), Vec2(x, 1)});
    f.probabilities.push_back(p);
    return f;
  };
  rows.push_back(row("s1", "a", 0.25, 1));
  rows.push_back(row("s1", "b", 0.5, 2));
  rows.push_back(row("s1", "a", 0.75, 3));
  rows.push_back(row("s2", "a", 1.0, 4));  // same track id, another scenario
  rows.push_back(row("s1", "b", 0.5, 5));
  const fs::path path = prime::testing::scratch_dir("av2_submission_groups") / "rows.parquet";
  write_av2_submission_file(path.string(), rows);
  const std::vector<SubmissionForecast> back = read_av2_submission(path.string());
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].track_id, "a");
  EXPECT_EQ(back[0].probabilities, (std::vector<double>{0.25, 0.75}));
  EXPECT_EQ(back[0].trajectories[1][0].x(), 3);
  EXPECT_EQ(back[1].track_id, "b");
  EXPECT_EQ(back[1].trajectories[1][0].x(), 5);
  EXPECT_EQ(back[2].scenario_id, "s2");
  EXPECT_EQ(back[2].probabilities, (std::vector<double>{1.0}));
  EXPECT_TRUE(av2_submission_problems(back, {.horizon = 2}).empty());
  // Given one row at a time, the same (scenario, track) twice is a problem.
  std::size_t repeats = 0;
  for (const std::string& problem : av2_submission_problems(rows, {.horizon = 2}))
    repeats += problem.find("given again") != std::string::npos;
  EXPECT_EQ(repeats, 2u);  // a and b of s1
}

TEST(Av2Submission, MissingOrMistypedColumnsAreNamed) {
  for (const char* missing : {"scenario_id", "track_id", "probability", "predicted_trajectory_x",
                              "predicted_trajectory_y"}) {
    std::vector<ColumnToWrite> columns;
    for (auto& c : raw_columns(small_raw()))
      if ((c.list ? c.list->name : c.column.name) != missing) columns.push_back(c);
    const fs::path path = write_raw("av2_submission_missing", "missing.parquet", columns);
    const std::string message = read_error_of([&] { read_av2_submission(path.string()); });
    EXPECT_NE(message.find(path.string() + ": missing column \"" + missing + "\""), std::string::npos)
        << message;
  }
  // Trajectories stored flat rather than as lists.
  std::vector<ColumnToWrite> flat = raw_columns(small_raw());
  flat[3] = ColumnToWrite{};
  flat[3].column.name = "predicted_trajectory_x";
  flat[3].column.type = PhysicalType::Double;
  flat[3].column.values = std::vector<double>(4, 1.0);
  const fs::path path = write_raw("av2_submission_flat", "flat.parquet", flat);
  const std::string message = read_error_of([&] { read_av2_submission(path.string()); });
  EXPECT_NE(message.find("column predicted_trajectory_x is a flat DOUBLE column, expected a LIST"),
            std::string::npos)
      << message;
  EXPECT_NE(read_error_of([&] { read_av2_submission("/nonexistent/sub.parquet"); })
                .find("/nonexistent/sub.parquet: cannot open"),
            std::string::npos);
}

TEST(Av2Submission, BadRowsNameTheRowAndColumn) {
  const auto expect_row_error = [](RawSubmission raw, const std::string& where,
                                   const std::string& what) {
    const fs::path path = write_raw("av2_submission_rows", "bad.parquet", raw_columns(raw));
    try {
      read_av2_submission(path.string());
      ADD_FAILURE() << "accepted: " << what;
    } catch (const ReadError& e) {
      EXPECT_EQ(e.file(), path.string());
      EXPECT_EQ(e.where(), where) << e.what();
      EXPECT_NE(e.problem().find(what), std::string::npos) << e.what();
    }
  };
  {
    RawSubmission raw = small_raw();
    raw.ys[2].pop_back();
    expect_row_error(raw, "row 2", "column predicted_trajectory_y has 2 values, predicted_trajectory_x 3");
  }
  {
    RawSubmission raw = small_raw();
    raw.xs[3].push_back(4);
    raw.ys[3].push_back(4);
    expect_row_error(raw, "row 3", "column predicted_trajectory_x has 4 values, row 0 3");
  }
  {
    RawSubmission raw = small_raw();
    raw.xs[1][2] = std::numeric_limits<double>::quiet_NaN();
    expect_row_error(raw, "row 1", "column predicted_trajectory_x holds nan at step 2");
  }
  {
    RawSubmission raw = small_raw();
    raw.ys[0][0] = -std::numeric_limits<double>::infinity();
    expect_row_error(raw, "row 0", "column predicted_trajectory_y holds -inf at step 0");
  }
  {
    RawSubmission raw = small_raw();
    raw.probabilities[3] = -0.25;
    expect_row_error(raw, "row 3", "column probability holds -0.25, expected a finite value >= 0");
  }
  {
    RawSubmission raw = small_raw();
    raw.probabilities[1] = std::numeric_limits<double>::infinity();
    expect_row_error(raw, "row 1", "column probability holds inf");
  }
  {
    RawSubmission raw = small_raw();
    raw.xs[2].clear();
    raw.ys[2].clear();
    expect_row_error(raw, "row 2", "column predicted_trajectory_x is an empty trajectory");
  }
  // Nulls: a null probability and a null element.
  {
    std::vector<ColumnToWrite> columns = raw_columns(small_raw());
    columns[2].optional = true;
    columns[2].column.valid = {1, 1, 0, 1};
    const fs::path path = write_raw("av2_submission_nulls", "null.parquet", columns);
    const std::string message = read_error_of([&] { read_av2_submission(path.string()); });
    EXPECT_NE(message.find(": row 2: column probability is null"), std::string::npos) << message;
  }
  {
    std::vector<ColumnToWrite> columns = raw_columns(small_raw());
    columns[4].list->element_valid.assign(12, 1);
    columns[4].list->element_valid[7] = 0;
    const fs::path path = write_raw("av2_submission_nulls", "null_element.parquet", columns);
    const std::string message = read_error_of([&] { read_av2_submission(path.string()); });
    EXPECT_NE(message.find(": row 2: column predicted_trajectory_y is null at step 1"), std::string::npos)
        << message;
  }
}

TEST(Av2Submission, OtherWritersTypesAreAccepted) {
  // float32 trajectories and probabilities (numpy float32 outputs), INT64 track ids,
  // REQUIRED fields and dictionary-encoded doubles on v2 pages (pyarrow's options).
  const RawSubmission raw = small_raw();
  std::vector<ColumnToWrite> columns = raw_columns(raw);
  columns[1].column.type = PhysicalType::Int64;
  columns[1].column.values = std::vector<std::int64_t>{7, 7, 8, 8};
  columns[2].column.type = PhysicalType::Float;
  columns[2].column.values = std::vector<float>(4, 0.5f);
  for (const std::size_t c : {3u, 4u}) {
    ListColumn& l = *columns[c].list;
    const auto wide = l.as<double>();
    l.type = PhysicalType::Float;
    l.values = std::vector<float>(wide.begin(), wide.end());
    columns[c].optional = false;
    columns[c].element_optional = false;
    columns[c].options.encoding = parquet::Encoding::RleDictionary;
    columns[c].options.page_version = parquet::DataPageVersion::V2;
  }
  const fs::path path = write_raw("av2_submission_types", "float32.parquet", columns);
  const std::vector<SubmissionForecast> back = read_av2_submission(path.string());
  ASSERT_EQ(back.size(), 2u);  // rows 0 and 1 are (s0, 7), rows 2 and 3 (s1, 8)
  EXPECT_EQ(back[0].scenario_id, "s0");
  EXPECT_EQ(back[0].track_id, "7");
  EXPECT_EQ(back[1].track_id, "8");
  EXPECT_EQ(back[1].probabilities, (std::vector<double>{0.5, 0.5}));
  ASSERT_EQ(back[1].trajectories.size(), 2u);
  EXPECT_EQ(back[1].trajectories[1], (Polyline{Vec2(3, -1), Vec2(2, -2), Vec2(3, -9)}));
}

TEST(Av2Submission, ProblemsReportTheChallengeRules) {
  std::vector<SubmissionForecast> s = sample_submission();
  EXPECT_TRUE(av2_submission_problems(s).empty());
  s[0].probabilities[0] += 1e-3;  // sums to 1.001
  s[1].trajectories.push_back(s[1].trajectories[0]);
  s[1].probabilities.push_back(0.0);  // seven modes, still summing to 1
  s[2].trajectories[3].pop_back();    // 59 steps
  const std::vector<std::string> problems = av2_submission_problems(s);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_NE(problems[0].find("track 138951: probabilities sum to 1.001"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find("track AV: 7 modes, at most 6"), std::string::npos) << problems[1];
  EXPECT_NE(problems[2].find("track 77: mode 3 has 59 steps, expected 60"), std::string::npos) << problems[2];
  // Within numpy.isclose's tolerance counts as 1.
  std::vector<SubmissionForecast> close = sample_submission();
  close[0].probabilities[0] += 5e-7;
  EXPECT_TRUE(av2_submission_problems(close).empty());
}

TEST(Av2Submission, WriterRefusesWhatTheReaderWould) {
  const auto refuses = [](std::vector<SubmissionForecast> s, const std::string& what) {
    try {
      write_av2_submission(s);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  std::vector<SubmissionForecast> s = sample_submission();
  s[1].probabilities.pop_back();
  refuses(s, "scenario 0a1e6f0a-1817-4a98-b02e-db8c9327d151, track AV: 6 trajectories but 5 probabilities");
  s = sample_submission();
  s[2].probabilities[4] = -0.1;
  refuses(s, "track 77, mode 4: probability -0.1");
  s = sample_submission();
  s[0].trajectories[1][30].x() = std::numeric_limits<double>::quiet_NaN();
  refuses(s, "track 138951, mode 1: non-finite coordinate");
  s = sample_submission();
  s[2].trajectories[0].resize(59);
  refuses(s, "track 77, mode 0: trajectory of 59 points, the file's first has 60");
  s = sample_submission();
  s[0].trajectories[0].clear();
  refuses(s, "mode 0: empty trajectory");
  // An empty submission is a valid (empty) file.
  const ParquetFile empty = ParquetFile::parse("empty.parquet", write_av2_submission({}));
  EXPECT_EQ(empty.num_rows(), 0);
  EXPECT_THROW(write_av2_submission_file("/nonexistent/dir/sub.parquet", sample_submission()),
               std::runtime_error);
}

TEST(Av2Submission, TruncatedAndCorruptedFilesOnlyThrowReadError) {
  // A small submission so every truncation point can be tried.
  std::vector<SubmissionForecast> s = sample_submission();
  s.resize(2);
  for (auto& f : s)
    for (auto& line : f.trajectories) line.resize(8);
  const std::string bytes = write_av2_submission(s);
  const fs::path dir = prime::testing::scratch_dir("av2_submission_fuzz");
  const std::string path = (dir / "fuzz.parquet").string();
  const auto read_expecting_error = [&](const std::string& corrupt, bool must_fail,
                                        const std::string& note) {
    prime::testing::write_file(path, corrupt);
    try {
      const std::vector<SubmissionForecast> back = read_av2_submission(path);
      EXPECT_FALSE(must_fail) << note << ": read without error";
      return false;
    } catch (const ReadError& e) {
      EXPECT_EQ(e.file(), path) << note;
      return true;
    }
  };
  for (std::size_t cut = 0; cut < bytes.size(); ++cut)
    read_expecting_error(bytes.substr(0, cut), true, "cut at " + std::to_string(cut));

  std::mt19937 random(77);
  std::uint32_t footer_length = 0;
  for (int i = 0; i < 4; ++i)
    footer_length |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[bytes.size() - 8 + i]))
                     << (8 * i);
  const std::size_t footer = bytes.size() - 8 - footer_length;
  std::size_t errors = 0;
  const int trials = 1500;
  for (int trial = 0; trial < trials; ++trial) {
    std::string corrupt = bytes;
    const int changes = 1 + static_cast<int>(random() % 3);
    for (int k = 0; k < changes; ++k) {
      const std::size_t at = trial % 2 ? footer + random() % (bytes.size() - footer)
                                       : random() % bytes.size();
      corrupt[at] = static_cast<char>(corrupt[at] ^ (1 + random() % 255));
    }
    errors += read_expecting_error(corrupt, false, "trial " + std::to_string(trial));
  }
  std::cout << "[ fuzz   ] " << trials << " corrupted submissions, " << errors << " ReadErrors\n";
  EXPECT_GT(errors, static_cast<std::size_t>(trials) / 4);
}


// ---- the challenge's two forms (av2-api's ChallengeSubmission) ----------------------------
// av2-api (src/av2/datasets/motion_forecasting/eval/submission.py) defines a submission as
// scenario_id -> (ScenarioProbabilities (K,), {track_id: TrackTrajectories (K, 60, 2)}):
// ONE probability vector per scenario, and to_parquet writes the columns SUBMISSION_COL_NAMES
// = scenario_id, track_id, probability, predicted_trajectory_x, predicted_trajectory_y.

std::vector<AgentForecast> agents_of(const std::vector<SubmissionForecast>& forecasts) {
  std::vector<AgentForecast> out;
  for (const auto& f : forecasts) out.push_back({f, f.track_id == "138951" || f.track_id == "77"});
  return out;
}

TEST(Av2ChallengeForm, SingleAgentHoldsTheFocalTrackOfEachScenario) {
  const auto challenge = challenge_submission(agents_of(sample_submission()), SubmissionForm::SingleAgent);
  ASSERT_EQ(challenge.size(), 2u);
  EXPECT_EQ(challenge[0].track_id, "138951");
  EXPECT_EQ(challenge[1].track_id, "77");
  EXPECT_EQ(challenge[0].probabilities, sample_submission()[0].probabilities);
  EXPECT_TRUE(av2_submission_problems(challenge).empty());
  const fs::path file = prime::testing::scratch_dir("av2_single") / "single.parquet";
  write_av2_submission_file(file.string(), challenge);
  const auto back = read_av2_submission(file.string());
  ASSERT_EQ(back.size(), challenge.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].track_id, challenge[i].track_id);
    EXPECT_EQ(back[i].probabilities, challenge[i].probabilities);
    EXPECT_EQ(back[i].trajectories, challenge[i].trajectories);
  }
}

TEST(Av2ChallengeForm, MultiAgentSharesOneProbabilityVectorPerScenario) {
  const auto input = sample_submission();
  const auto challenge = challenge_submission(agents_of(input), SubmissionForm::MultiAgent);
  ASSERT_EQ(challenge.size(), 3u);
  // The first scenario's two tracks carry the same vector, summing to 1 (np.isclose).
  EXPECT_EQ(challenge[0].probabilities, challenge[1].probabilities);
  double sum = 0;
  for (double p : challenge[0].probabilities) sum += p;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  // Modes are ranked: the most probable first, with its own trajectory.
  EXPECT_TRUE(std::is_sorted(challenge[0].probabilities.rbegin(), challenge[0].probabilities.rend()));
  EXPECT_EQ(challenge[0].trajectories[0], input[0].trajectories[0]);  // 1/(0+1.7) is the largest
  EXPECT_TRUE(av2_submission_problems(challenge).empty());

  // Round trip through the file, and the file as av2-api reads it: every row of a scenario
  // holds one of the K shared probabilities, so from_parquet's per-scenario vector (taken
  // from the last track's rows) is the vector of every track.
  const fs::path file = prime::testing::scratch_dir("av2_multi") / "multi.parquet";
  write_av2_submission_file(file.string(), challenge);
  const auto back = read_av2_submission(file.string());
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].scenario_id, challenge[i].scenario_id);
    EXPECT_EQ(back[i].probabilities, challenge[i].probabilities);
    EXPECT_EQ(back[i].trajectories, challenge[i].trajectories);
  }
  const ParquetFile parquet = ParquetFile::open(file.string());
  std::vector<std::string> names;
  for (const auto& c : parquet.columns()) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"scenario_id", "track_id", "probability", "predicted_trajectory_x",
                                             "predicted_trajectory_y"}));
  EXPECT_EQ(parquet.columns()[0].logical_type, parquet::kLogicalString);  // str
  EXPECT_EQ(parquet.columns()[1].logical_type, parquet::kLogicalString);  // str
  EXPECT_EQ(parquet.columns()[2].type, PhysicalType::Double);             // float
  // EXPECTED_PREDICTION_SHAPE (60, 2): each row's x and y lists hold 60 doubles.
  for (const char* column : {"predicted_trajectory_x", "predicted_trajectory_y"}) {
    const ListColumn lists = parquet.read_list_column(column);
    ASSERT_EQ(lists.size(), 18u);
    for (std::size_t row = 0; row < lists.size(); ++row) EXPECT_EQ(lists.length(row), kAv2ChallengeHorizon);
  }
}

TEST(Av2ChallengeForm, RefusesAnotherHorizonNamingTheAv2Setting) {
  auto input = sample_submission();
  for (auto& t : input[2].trajectories) t.resize(30);
  for (const SubmissionForm form : {SubmissionForm::SingleAgent, SubmissionForm::MultiAgent}) {
    try {
      challenge_submission(agents_of(input), form);
      ADD_FAILURE() << "a 30-step forecast was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("--setting av2"), std::string::npos) << message;
      EXPECT_NE(message.find("has 30"), std::string::npos) << message;
    }
  }
}

TEST(Av2ChallengeForm, SingleAgentNeedsTheFocalForecast) {
  auto agents = agents_of(sample_submission());
  agents[0].focal = false;
  EXPECT_THROW(challenge_submission(agents, SubmissionForm::SingleAgent), std::invalid_argument);
}

}  // namespace
}  // namespace prime::io

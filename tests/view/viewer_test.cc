#include "talon/view/viewer.h"

#include <gtest/gtest.h>

#include <functional>

#include <memory>

#include "temp_dir.h"

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/sim/report.h"

namespace talon::view {
namespace {

using Json = nlohmann::ordered_json;

Vec3 point(const Json& j) {
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

class ViewerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pipeline_ = new planner::Pipeline(planner::Pipeline::load());
    Vec6 c;
    c << -1.5, 0.2, 0.5, 1.5, -0.3, 0.4;
    const planner::PlanResult plan =
        pipeline_->plan(scene::Condition::fromVector(c), *pipeline_->heuristic());
    tmp_ = new test::TempDir();
    const std::string path = tmp_->file("t.json");
    planner::writeTrajectoryFile(path, *pipeline_, plan);
    file_ = new planner::TrajectoryFile(planner::readTrajectoryFile(path, *pipeline_));
    sim_ = new sim::SimSettings(sim::loadSimSettings(sim::defaultSimPath()));
    const sim::Simulator simulator(pipeline_->robot(), pipeline_->scene(), *sim_);
    log_ = new std::vector<sim::LogRow>();
    sim::RunOptions logging;
    logging.log = log_;
    simulator.run(file_->reference, 3, logging);
  }
  static void TearDownTestSuite() {
    delete log_;
    delete sim_;
    delete file_;
    delete tmp_;
    delete pipeline_;
  }
  static planner::Pipeline* pipeline_;
  static test::TempDir* tmp_;
  static planner::TrajectoryFile* file_;
  static sim::SimSettings* sim_;
  static std::vector<sim::LogRow>* log_;
};
planner::Pipeline* ViewerTest::pipeline_ = nullptr;
test::TempDir* ViewerTest::tmp_ = nullptr;
planner::TrajectoryFile* ViewerTest::file_ = nullptr;
sim::SimSettings* ViewerTest::sim_ = nullptr;
std::vector<sim::LogRow>* ViewerTest::log_ = nullptr;

// Every drawn link has its physical length in every sample, and the drawn end effector is the
// trajectory's: the IK (plan) and FK (drawing) of the arm agree with the robot file.
void expectRigidArm(const Json& track, const robot::RobotParams& robot) {
  const double la = robot.delta.upper_arm_m, lf = robot.delta.forearm_m;
  const std::size_t n = track["t"].size();
  ASSERT_GT(n, 10u);
  for (std::size_t k = 0; k < n; ++k)
    for (int i = 0; i < 3; ++i) {
      const Vec3 s = point(track["shoulders"][k][i]), e = point(track["elbows"][k][i]),
                 w = point(track["wrists"][k][i]);
      ASSERT_NEAR((e - s).norm(), la, 1e-9) << "sample " << k << " arm " << i;
      ASSERT_NEAR((w - e).norm(), lf, 1e-6) << "sample " << k << " arm " << i;
    }
}

TEST_F(ViewerTest, PlannedTrackIsTheTrajectoryWithARigidArm) {
  const Json track = trackJson(pipeline_->robot(), plannedPoses(*pipeline_, *file_, *sim_));
  expectRigidArm(track, pipeline_->robot());
  const traj::SampledTrajectory& s = file_->reference;
  ASSERT_EQ(track["t"].size(), static_cast<std::size_t>(s.size()));
  // The drawn end effector is the planned one (world frame, flatness attitude) at every sample.
  const std::vector<Vec3> ee = pipeline_->model().endEffectorPositions(s);
  for (int k = 0; k < s.size(); ++k) {
    ASSERT_LT((point(track["ee"][k]) - ee[k]).norm(), 1e-6) << "sample " << k;
    ASSERT_LT((point(track["platform"][k]) - s.p_b[k]).norm(), 1e-12);
  }
  // The gripper is open at the start and closed from t_g on.
  const int kg = static_cast<int>(std::ceil(s.grasp_time_s * s.rate_hz));
  EXPECT_EQ(track["gripper"][0].get<double>(), 0.0);
  EXPECT_EQ(track["gripper"][kg].get<double>(), 1.0);
  EXPECT_FALSE(track.contains("object"));
}

TEST_F(ViewerTest, FlownTrackFollowsTheLogThroughItsCsv) {
  // Through the file, as `talon view --rollout` reads it.
  const std::string path = tmp_->file("log.csv");
  writeFileAtomic(path, sim::logCsv(*log_));
  const std::vector<sim::LogRow> read = sim::readLogCsv(path);
  ASSERT_EQ(read.size(), log_->size());
  for (std::size_t k = 0; k < read.size(); ++k) {
    ASSERT_LT((read[k].p_W - (*log_)[k].p_W).norm(), 2e-6);
    ASSERT_LT((read[k].R_WB - (*log_)[k].R_WB).norm(), 1e-6);
    ASSERT_EQ(read[k].finger_contacts, (*log_)[k].finger_contacts);
  }
  const Json track =
      trackJson(pipeline_->robot(), flownPoses(pipeline_->scene(), read, pipeline_->robot()));
  expectRigidArm(track, pipeline_->robot());
  ASSERT_EQ(track["object"].size(), read.size());
  // The drawn end effector is the simulator's (FK of the logged servo angles), to the
  // simulator's own kinematic chain: within a few millimetres.
  double worst = 0.0;
  for (std::size_t k = 0; k < read.size(); ++k)
    worst = std::max(worst, (point(track["ee"][k]) - read[k].ee_W).norm());
  EXPECT_LT(worst, 5e-3);
  // The rollout completes: the gripper ends closed on the object, lifted.
  EXPECT_GT(track["gripper"].back().get<double>(), 0.5);
  EXPECT_GT(point(track["object"].back()).z(), point(track["object"][0]).z() + 0.02);
}

TEST_F(ViewerTest, LogReaderRefusesDamagedFiles) {
  const std::string good = sim::logCsv(*log_);
  const auto refused = [&](const std::string& name, const std::string& text) {
    const std::string path = tmp_->write(name, text);
    EXPECT_THROW(sim::readLogCsv(path), InputError) << name;
  };
  refused("empty.csv", "");
  refused("header.csv", sim::logCsvHeader() + "\n");
  refused("truncated.csv", good.substr(0, good.size() / 2 - 7));
  std::string old_header = good;
  old_header.replace(old_header.find(",qw,qx,qy,qz"), 12, "");
  refused("old.csv", old_header);
  // The first row's time cell, replaced whole: a number out of range, one that is not finite.
  const std::size_t row = good.find('\n') + 1;
  const std::size_t cell = good.find(',', row) - row;
  const auto withTime = [&](const std::string& t) {
    std::string text = good;
    text.replace(row, cell, t);
    return text;
  };
  const auto message = [&](const std::string& name, const std::string& text) {
    try {
      sim::readLogCsv(tmp_->write(name, text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("huge.csv", withTime("1e300")).find("out of range"), std::string::npos);
  EXPECT_NE(message("inf.csv", withTime("1e999")).find("not finite"), std::string::npos);
  EXPECT_NE(message("word.csv", withTime("nan")).find("not a decimal number"), std::string::npos);
  std::string flipped = good;  // the last row's qw changed: no longer a rotation
  const std::size_t last_row = flipped.rfind('\n', flipped.size() - 2) + 1;
  std::size_t qw = last_row;
  for (int comma = 0; comma < 23; ++comma)
    qw = flipped.find(',', qw) + 1;
  flipped.replace(qw, flipped.find(',', qw) - qw, "0.5000000");
  refused("flipped.csv", flipped);
  std::string reversed = good;  // time going backwards
  const std::size_t second = reversed.find('\n', reversed.find('\n') + 1) + 1;
  reversed.replace(second, 1, "9");
  refused("reversed.csv", reversed);
}

TEST(ViewPage, InlinesDataAndScriptSoNeitherCanCloseItsElement) {
  const std::string tpl =
      "<html><body>\n<!-- TALON_VIEWER_DATA -->\n<!-- TALON_VIEWER_SCRIPT -->\n</body></html>";
  // A title that would close the data element, one that would put the HTML parser into its
  // double-escaped state ("<!--<script"), and invalid UTF-8 (a file name).
  const Json data = {{"title", "</script><script>alert(1)</script> <!--<script> bad\xff"}};
  const std::string page = viewPage(tpl, "var s = '</script>';", data);
  // Only the two closing tags the page itself writes remain, and no '<' of the data.
  std::size_t closes = 0;
  for (std::size_t at = page.find("</script>"); at != std::string::npos;
       at = page.find("</script>", at + 1))
    ++closes;
  EXPECT_EQ(closes, 2u);
  EXPECT_EQ(page.find("<!--<script"), std::string::npos);
  EXPECT_NE(
      page.find("\\u003c/script>\\u003cscript>alert(1)\\u003c/script> \\u003c!--\\u003cscript>"),
      std::string::npos)
      << page;
  EXPECT_NE(page.find("bad\xEF\xBF\xBD"), std::string::npos);  // U+FFFD for the bad byte
  EXPECT_NE(page.find("var s = '<\\/script>';"), std::string::npos);
  // The JSON still parses to the same title (the escapes mean the same characters).
  const std::size_t from = page.find('>', page.find("talon-data")) + 1;
  const Json back = Json::parse(page.substr(from, page.find("</script>", from) - from));
  EXPECT_EQ(back["title"].get<std::string>().substr(0, 9), "</script>");
  EXPECT_THROW(viewPage("<html></html>", "", data), InputError);
  EXPECT_THROW(viewPage(tpl + tpl, "", data), InputError);
  EXPECT_THROW(viewPage(tpl, "var a = 1; <!-- x", data), InputError);
}

TEST_F(ViewerTest, ARolloutOfAnotherTrajectoryIsRefused) {
  EXPECT_EQ(rolloutMismatch(file_->reference, pipeline_->robot(), pipeline_->scene(), *log_), "");
  // The same log against a trajectory shifted by 2 cm: another plan.
  traj::SampledTrajectory other = file_->reference;
  for (Vec3& p : other.p_b)
    p.x() += 0.02;
  EXPECT_NE(rolloutMismatch(other, pipeline_->robot(), pipeline_->scene(), *log_)
                .find("another trajectory"),
            std::string::npos);
  std::vector<sim::LogRow> settle_only;
  for (const sim::LogRow& r : *log_)
    if (r.t < 0.0) settle_only.push_back(r);
  EXPECT_NE(rolloutMismatch(file_->reference, pipeline_->robot(), pipeline_->scene(), settle_only),
            "");
}

// Issue 22, item 11: every row is checked, not only those on the trajectory's grid. A log read
// back from its CSV (times to 3 decimals, positions to 6) is a rollout; each forgery of one kind
// is refused with its reason, also when one genuine row is left in it.
TEST_F(ViewerTest, EveryRowOfARolloutLogIsChecked) {
  const std::string path = tmp_->file("l.csv");
  writeFileAtomic(path, sim::logCsv(*log_));
  const std::vector<sim::LogRow> read = sim::readLogCsv(path);
  ASSERT_EQ(read.size(), log_->size());
  EXPECT_EQ(rolloutMismatch(file_->reference, pipeline_->robot(), pipeline_->scene(), read), "");

  auto refusedFor = [&](std::vector<sim::LogRow> forged, const char* reason) {
    const std::string why =
        rolloutMismatch(file_->reference, pipeline_->robot(), pipeline_->scene(), forged);
    EXPECT_NE(why.find(reason), std::string::npos) << "got: '" << why << "'";
  };
  // 500 m flown positions with one genuine row (the probe of the issue), then the same with
  // the references moved too.
  std::vector<sim::LogRow> far = read;
  for (std::size_t i = 1; i < far.size(); ++i)
    far[i].p_W += Vec3(500.0, 0.0, 0.0);
  refusedFor(far, "beyond the simulator's");
  for (std::size_t i = 1; i < far.size(); ++i)
    far[i].p_ref_W += Vec3(500.0, 0.0, 0.0);
  refusedFor(far, "another trajectory");
  // One row between two rows of the grid (its reference interpolated correctly).
  std::vector<sim::LogRow> off = read;
  const std::size_t mid = off.size() / 2;
  sim::LogRow extra = off[mid];
  extra.t = 0.5 * (off[mid].t + off[mid + 1].t);
  extra.p_ref_W = 0.5 * (off[mid].p_ref_W + off[mid + 1].p_ref_W);
  off.insert(off.begin() + static_cast<long>(mid) + 1, extra);
  refusedFor(off, "off its own grid");
  // A row long after the end, on the grid's spacing by construction of the whole log.
  std::vector<sim::LogRow> late = read;
  for (sim::LogRow& r : late)
    r.t += 1e3;
  refusedFor(late, "outside");
  // An end effector 3 m from its platform; an object 1 km away.
  std::vector<sim::LogRow> arm = read;
  arm.back().ee_W = arm.back().p_W + Vec3(0.0, 0.0, -3.0);
  refusedFor(arm, "beyond the arm's reach");
  std::vector<sim::LogRow> object = read;
  object[mid].object_W = Vec3(1e3, 0.0, 0.0);
  refusedFor(object, "its object");
  // A platform reference 2 cm off at one instant (beyond any rounding).
  std::vector<sim::LogRow> nudged = read;
  nudged[mid].p_ref_W.z() += 0.02;
  refusedFor(nudged, "another trajectory");
  refusedFor(std::vector<sim::LogRow>(read.begin(), read.begin() + 1), "at least 2");
  // Stop 31 (probes 256-286): values no robot flies, and an object elsewhere than the scene's
  // (each was drawn).
  const auto edited = [&](const std::function<void(sim::LogRow*)>& edit) {
    std::vector<sim::LogRow> e = read;
    edit(&e[mid]);
    return e;
  };
  refusedFor(edited([](sim::LogRow* r) { r->gripper = -0.5; }), "its finger closure");
  refusedFor(edited([](sim::LogRow* r) { r->tilt_deg = 1e6; }), "its tilt");
  refusedFor(edited([](sim::LogRow* r) { r->joints[1] = 40.0; }), "its servo angle 1");
  refusedFor(edited([](sim::LogRow* r) { r->thrust_n = -3.0; }), "its collective thrust");
  std::vector<sim::LogRow> moved = read;
  for (sim::LogRow& r : moved)
    r.object_W += Vec3(50.0, 50.0, 0.0);
  refusedFor(moved, "its object starts");
}

}  // namespace
}  // namespace talon::view

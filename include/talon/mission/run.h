/// @file
/// Flying a mission (issue 24): every leg planned with the deployed planner of its task in its
/// own local frame, from where the flight saw the objects before it, and flown on in one
/// continuous MuJoCo rollout (sim::MissionFlight) with every object in the world. The next
/// leg starts where the last one's reference ended (its staging point, mission::legEnd); the
/// mission stops at the first leg that is not planned or not flown to its task's success, and
/// reports which leg and why.
///
///     Mission --plan leg k (deploy::Session of its scene)--> reference --fly on--> Outcome
///             <--where the objects are now (+ perception error)--------------------'
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "talon/deploy/session.h"
#include "talon/mission/mission.h"
#include "talon/sim/simulator.h"

namespace talon::mission {

/// The files a mission is planned and flown with: the grasp's and the place's sessions (their
/// robot, optimizer, heuristic, models and deploy settings; the scene files give each leg its
/// task's grasp / place specs and condition ranges), the simulator settings of the grasp's.
struct MissionFiles {
  deploy::SessionFiles grasp = deploy::SessionFiles::forTask(scene::TaskKind::kGrasp);
  deploy::SessionFiles place = deploy::SessionFiles::forTask(scene::TaskKind::kPlace);
};

/// One leg as planned and flown.
struct LegReport {
  int leg = 0;
  LegKind kind = LegKind::kGrasp;
  std::string object;
  Vec3 start_W = Vec3::Zero(), end_W = Vec3::Zero();  ///< the platform's [m]
  Vec3 key_W = Vec3::Zero();                          ///< grasp point / release point [m]
  bool planned = false;                               ///< the deployed planner accepted a plan
  int calls = 0;                                      ///< optimizer calls it made
  double planning_ms = 0.0;  ///< its wall time (prior, optimizer, critic) [ms]
  double t_start_s = 0.0;    ///< mission time of the leg's t = 0 (0: the first leg's) [s]
  double duration_s = 0.0;   ///< its reference's duration [s]
  bool flown = false;        ///< flown (planned)
  sim::Outcome outcome;      ///< the rollout's labels (flown)
  bool success = false;      ///< planned and flown to its task's success
  std::string failure;       ///< "none", "not_planned" or the outcome's failure name
  std::string detail;        ///< why (the rejection, the outcome's detail)
  /// Grasp: the end effector's horizontal offset from the object at touch; place: the object's
  /// horizontal offset from its target where it came to rest (-1: not measured) [m].
  double offset_m = -1.0;
  /// At the leg's start: the object's horizontal offset from the grasp point and its tilt from
  /// upright (a place: how the grasp leg left it in the gripper) [m], [deg].
  double in_hand_offset_m = 0.0, in_hand_tilt_deg = 0.0;
};

/// A mission as planned and flown.
struct MissionReport {
  std::string name, source;
  std::uint64_t seed = 0;
  std::vector<LegReport> legs;        ///< every leg planned, up to and with the failing one
  int legs_total = 0;                 ///< the mission's legs
  int failed_leg = -1;                ///< the leg that stopped the mission (-1: none)
  double flight_s = 0.0;              ///< first leg's t = 0 to the last flown reference's end [s]
  double planning_ms = 0.0;           ///< all legs' planning [ms]
  scene::Scene world;                 ///< the world (withWorld; for pictures)
  std::vector<std::string> objects;   ///< the objects' names
  std::vector<Vec3> objects_start_W;  ///< where each object rested at the start [m]
  std::vector<Vec3> objects_end_W;    ///< where each object is at the end of the flight [m]
  /// Every leg planned and flown to its success.
  bool success() const { return failed_leg < 0 && static_cast<int>(legs.size()) == legs_total; }
  int legsSucceeded() const;
};

/// Every object's centre at the reference rate over the flight (mission time) [s], [m].
struct ObjectPaths {
  std::vector<double> t;
  std::vector<std::vector<Vec3>> centres;  ///< per object, one per t
};

/// What a mission run records besides the report.
struct MissionOptions {
  /// The whole flight's log (mission time; LogRow::object_W: the leg's object; may be null).
  std::vector<sim::LogRow>* log = nullptr;
  /// Called at the reference rate with mission time (frames).
  sim::StepObserver observer;
  /// Receives every object's centre at the reference rate (may be null).
  ObjectPaths* paths = nullptr;
  /// Called after each leg (progress).
  std::function<void(const LegReport&)> on_leg;
};

/// Plans and flies @p mission with the randomization of @p seed (each object's yaw, each leg's
/// perception error: the grasped object is seen at its true centre plus the profile's offset).
/// Throws for bad files; a leg that fails is a report, never an exception.
MissionReport flyMission(const Mission& mission, const MissionFiles& files, std::uint64_t seed,
                         const MissionOptions& options = {});

/// DIR/mission.json's document: `legs` (kind, object, success, offset_m, planning_ms, calls,
/// failure, detail, times), then the mission's totals (success, legs succeeded, failed leg,
/// flight_s, planning_ms) and where the objects ended.
nlohmann::ordered_json missionJson(const MissionReport& report);
/// One line per leg and the totals, for people.
std::string missionSummary(const MissionReport& report);

}  // namespace talon::mission

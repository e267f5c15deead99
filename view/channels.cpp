#include "view/channels.hpp"

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

namespace auvsim::view {
namespace {

using nlohmann::json;

json Typed(const char* type, const char* description) {
  return {{"type", type}, {"description", description}};
}
json Num(const char* d) { return Typed("number", d); }
json Int(const char* d) { return Typed("integer", d); }
json Str(const char* d) { return Typed("string", d); }
json Bool(const char* d) { return Typed("boolean", d); }
/// A number that is null when it does not exist yet (no sample, no report).
json NumOrNull(const char* d) { return {{"type", {"number", "null"}}, {"description", d}}; }

/// An object with these properties, all required.
json Obj(std::initializer_list<std::pair<const char*, json>> properties, const char* title = "",
         const char* description = "") {
  json props = json::object();
  json required = json::array();
  for (const auto& [name, schema] : properties) {
    props[name] = schema;
    required.push_back(name);
  }
  json o = {{"type", "object"}, {"properties", props}, {"required", required}};
  if (title[0] != '\0') o["title"] = title;
  if (description[0] != '\0') o["description"] = description;
  return o;
}
json Arr(json items, const char* d) {
  return {{"type", "array"}, {"items", std::move(items)}, {"description", d}};
}
/// A map of counts by name (outcome, drop reason).
json Counts(const char* d) {
  return {{"type", "object"}, {"additionalProperties", {{"type", "integer"}}}, {"description", d}};
}

json Time() {
  return Obj({{"sec", Int("seconds (sim time)")}, {"nsec", Int("nanoseconds, 0..999999999")}},
             "time", "sim time of the sample");
}
json Duration() { return Obj({{"sec", Int("seconds")}, {"nsec", Int("nanoseconds")}}, "duration"); }
json Vector3() {
  return Obj({{"x", Num("x (m)")}, {"y", Num("y (m)")}, {"z", Num("z (m)")}}, "foxglove.Vector3");
}
json Quaternion() {
  return Obj({{"x", Num("x")}, {"y", Num("y")}, {"z", Num("z")}, {"w", Num("w")}},
             "foxglove.Quaternion");
}
json Pose() {
  return Obj({{"position", Vector3()}, {"orientation", Quaternion()}}, "foxglove.Pose");
}
json Color() {
  return Obj({{"r", Num("0..1")}, {"g", Num("0..1")}, {"b", Num("0..1")}, {"a", Num("0..1")}},
             "foxglove.Color");
}

json PosesInFrame() {
  return Obj({{"timestamp", Time()},
              {"frame_id", Str("ned: x north, y east, z down (m)")},
              {"poses", Arr(Pose(), "one per vehicle, in the scenario's order")}},
             "foxglove.PosesInFrame");
}

json SceneUpdate() {
  const json deletion =
      Obj({{"timestamp", Time()}, {"type", Int("0 MATCHING_ID, 1 ALL")}, {"id", Str("entity id")}},
          "foxglove.SceneEntityDeletion");
  const json key_value =
      Obj({{"key", Str("key")}, {"value", Str("value")}}, "foxglove.KeyValuePair");
  const json arrow = Obj({{"pose", Pose()},
                          {"shaft_length", Num("m")},
                          {"shaft_diameter", Num("m")},
                          {"head_length", Num("m")},
                          {"head_diameter", Num("m")},
                          {"color", Color()}},
                         "foxglove.ArrowPrimitive");
  const auto shape = [](const char* title) {
    return Obj({{"pose", Pose()}, {"size", Vector3()}, {"color", Color()}}, title);
  };
  const json line = Obj({{"type", Int("0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST")},
                         {"pose", Pose()},
                         {"thickness", Num("m, or pixels when scale_invariant")},
                         {"scale_invariant", Bool("thickness in pixels")},
                         {"points", Arr(Vector3(), "points")},
                         {"color", Color()},
                         {"colors", Arr(Color(), "per-point colours (empty: color)")},
                         {"indices", Arr(Int("index"), "indices into points (empty: all)")}},
                        "foxglove.LinePrimitive");
  const json text = Obj({{"pose", Pose()},
                         {"billboard", Bool("faces the camera")},
                         {"font_size", Num("size")},
                         {"scale_invariant", Bool("font_size in pixels")},
                         {"color", Color()},
                         {"text", Str("text")}},
                        "foxglove.TextPrimitive");
  const json unused = Arr(json::object(), "not used: always empty");
  const json entity =
      Obj({{"timestamp", Time()},
           {"frame_id", Str("ned")},
           {"id", Str("vehicle/<id>")},
           {"lifetime", Duration()},
           {"frame_locked", Bool("false")},
           {"metadata", Arr(key_value, "leader, kind")},
           {"arrows", Arr(arrow, "heading (body x axis)")},
           {"cubes", Arr(shape("foxglove.CubePrimitive"), "desired position")},
           {"spheres", Arr(shape("foxglove.SpherePrimitive"), "true position, estimate")},
           {"cylinders", unused},
           {"lines", Arr(line, "to the leader, coloured by information age")},
           {"triangles", unused},
           {"texts", Arr(text, "the vehicle id")},
           {"models", unused}},
          "foxglove.SceneEntity");
  return Obj({{"deletions", Arr(deletion, "none")}, {"entities", Arr(entity, "one per vehicle")}},
             "foxglove.SceneUpdate");
}

json FrameTransforms() {
  const json tf = Obj({{"timestamp", Time()},
                       {"parent_frame_id", Str("world (x east, y north, z up)")},
                       {"child_frame_id", Str("ned")},
                       {"translation", Vector3()},
                       {"rotation", Quaternion()}},
                      "foxglove.FrameTransform");
  return Obj({{"transforms", Arr(tf, "world -> ned")}}, "foxglove.FrameTransforms");
}

json Log() {
  return Obj({{"timestamp", Time()},
              {"level", Int("1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL")},
              {"message", Str("what happened")},
              {"name", Str("event kind: link_profile, link_command, vehicle_silent, ...")},
              {"file", Str("empty")},
              {"line", Int("0")}},
             "foxglove.Log");
}

json RunStatus() {
  return Obj(
      {{"timestamp", Time()},
       {"t", Num("sim time (s)")},
       {"scenario", Str("scenario name")},
       {"duration_s", Num("planned duration (s)")},
       {"vehicles", Int("vehicles in the scenario")},
       {"reporting", Int("vehicles with truth at t")},
       {"silent", Arr(Int("id"), "vehicles whose truth stopped (process died or stalled)")},
       {"leader_error_m", NumOrNull("|eta1_gl - eta1_gld| (m)")},
       {"worst_pair_m", NumOrNull("largest |eta1_f - eta1_l - d| at t (m)")},
       {"worst_pair_follower", Int("its follower (0: none)")},
       {"delivery_ratio", NumOrNull("delivered / sent over all links, reports at least 1 s old")},
       {"miss_rate", NumOrNull("deadline misses / ticks over all agents")},
       {"slowest_id", Int("agent with the highest miss rate (0: none missed)")},
       {"slowest_miss_rate", Num("its miss rate")},
       {"overruns", Int("deadline misses over all agents")}},
      "auvsim.RunStatus");
}

json VehicleStates() {
  const json v = Obj({{"id", Int("vehicle id")},
                      {"leader", Int("its leader (0: the global leader)")},
                      {"x", Num("true north (m)")},
                      {"y", Num("true east (m)")},
                      {"z", Num("true down (m)")},
                      {"phi", Num("roll (rad)")},
                      {"theta", Num("pitch (rad)")},
                      {"psi", Num("yaw (rad)")},
                      {"u", Num("surge (m/s)")},
                      {"v", Num("sway (m/s)")},
                      {"w", Num("heave (m/s)")},
                      {"xd", Num("desired north (m)")},
                      {"yd", Num("desired east (m)")},
                      {"zd", Num("desired down (m)")},
                      {"xe", Num("its own estimate, north (m): what it sends")},
                      {"ye", Num("estimate east (m)")},
                      {"ze", Num("estimate down (m)")},
                      {"info_age_s", NumOrNull("age of its newest leader sample (s); null: none")},
                      {"ticks", Int("loop ticks on time")},
                      {"overruns", Int("deadline misses")},
                      {"accepted", Int("leader samples accepted")},
                      {"stale", Int("leader samples older than the newest")},
                      {"rejected", Int("leader samples rejected")}},
                     "auvsim.VehicleState");
  return Obj({{"timestamp", Time()},
              {"t", Num("sim time (s)")},
              {"vehicles", Arr(v, "the vehicles with truth at t, in the scenario's order")}},
             "auvsim.VehicleStates");
}

json PairStates() {
  const json p = Obj({{"leader", Int("leader id")},
                      {"follower", Int("follower id")},
                      {"error_m", Num("|eta1_f - eta1_l - d| (m)")},
                      {"ex", Num("north component (m)")},
                      {"ey", Num("east component (m)")},
                      {"ez", Num("down component (m)")},
                      {"info_age_s", NumOrNull("age of the follower's newest leader sample (s)")}},
                     "auvsim.PairState");
  return Obj({{"timestamp", Time()},
              {"t", Num("sim time (s)")},
              {"pairs", Arr(p, "every follower whose leader has truth at t")}},
             "auvsim.PairStates");
}

json LinkStats() {
  return Obj({{"timestamp", Time()},
              {"t", Num("sim time of the report (s)")},
              {"src", Int("sender")},
              {"dst", Int("receiver")},
              {"profile", Str("link profile active on the link")},
              {"sent", Int("samples the channel decided on")},
              {"delivered", Int("delivered")},
              {"dropped", Int("dropped")},
              {"in_flight", Int("in flight")},
              {"unintended_gaps", Int("samples missing in the input sequence")},
              {"delivery_ratio", NumOrNull("delivered / sent")},
              {"delay_mean_s", Num("t_rx - t_tx, mean (s)")},
              {"delay_p50_s", Num("median (s)")},
              {"delay_p99_s", Num("99th percentile (s)")},
              {"delay_max_s", Num("max (s)")},
              {"dropped_by_reason", Counts("dropped samples by reason")}},
             "auvsim.LinkStats");
}

json MediumFrame() {
  const json r =
      Obj({{"id", Int("receiver")},
           {"outcome", Str("delivered (to a follower of the sender), overheard, collision, noise, "
                           "half_duplex, out_of_range, ...")},
           {"t_rx", NumOrNull("delivered: delivery time (s)")}},
          "auvsim.FrameReception");
  return Obj({{"timestamp", Time()},
              {"t_start", Num("on the air from (sim s)")},
              {"airtime_s", Num("time on the air (s)")},
              {"sender", Int("sender id")},
              {"seq", Int("the sender's sample sequence number")},
              {"receivers", Arr(r, "every other node, by id")}},
             "auvsim.MediumFrame");
}

json MediumStats() {
  const json n = Obj({{"id", Int("node")},
                      {"airtime_s", Num("its time on the air (s)")},
                      {"sender", Counts("its MAC's counters")},
                      {"received", Counts("arrivals at it by outcome")},
                      {"overheard", Int("decoded from vehicles it does not listen to")}},
                     "auvsim.MediumNode");
  const json p = Obj({{"src", Int("sender")},
                      {"dst", Int("receiver")},
                      {"listened", Bool("dst's leader is src")},
                      {"outcomes", Counts("src's emissions at dst by outcome")}},
                     "auvsim.MediumPair");
  return Obj({{"timestamp", Time()},
              {"t", Num("sim time of the report (s)")},
              {"profile", Str("medium profile")},
              {"mac", Str("tdma, aloha, slotted_aloha, csma")},
              {"mode", Str("physics, protocol")},
              {"airtime_s", Num("one frame's time on the air (s)")},
              {"cycle_s", Num("TDMA cycle (s); 0 for unslotted MACs")},
              {"nodes", Arr(n, "per node")},
              {"pairs", Arr(p, "per directed pair that saw an emission")}},
             "auvsim.MediumStats");
}

json PlaybackState() {
  return Obj({{"timestamp", Time()},
              {"t", Num("playhead (sim s)")},
              {"t_start", Num("first sample (sim s)")},
              {"t_end", Num("last sample (sim s)")},
              {"playing", Bool("playing (else paused or ended)")},
              {"ended", Bool("reached the end of the recording")},
              {"speed", Num("sim s per wall s")}},
             "auvsim.PlaybackState");
}

ChannelInfo Make(Channel id, const char* topic, const json& schema) {
  return ChannelInfo{id, topic, schema["title"].get<std::string>(), schema.dump()};
}

}  // namespace

std::vector<ChannelInfo> ViewChannels(bool replay) {
  std::vector<ChannelInfo> out = {
      Make(kStatus, "/status", RunStatus()),
      Make(kVehicles, "/vehicles", VehicleStates()),
      Make(kPosesTrue, "/poses/true", PosesInFrame()),
      Make(kPosesEstimate, "/poses/estimate", PosesInFrame()),
      Make(kPosesDesired, "/poses/desired", PosesInFrame()),
      Make(kScene, "/scene", SceneUpdate()),
      Make(kTf, "/tf", FrameTransforms()),
      Make(kPairs, "/formation/pairs", PairStates()),
      Make(kLinks, "/links", LinkStats()),
      Make(kFrames, "/medium/frames", MediumFrame()),
      Make(kMediumStats, "/medium/stats", MediumStats()),
      Make(kEvents, "/events", Log()),
  };
  if (replay) out.push_back(Make(kPlayback, "/playback", PlaybackState()));
  return out;
}

}  // namespace auvsim::view

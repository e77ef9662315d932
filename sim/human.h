#pragma once
/// The procedural human: a skeleton of capsules sized by height (Drillis and Contini's segment
/// proportions), skinned by distance to the bones, a body-part label per vertex, posed by keyed
/// named poses with optional joint angles on top. No asset needed.
///
/// Object frame: x forward, y to the person's left, z up; the origin on the floor between the
/// feet of the standing person. The bind pose is `open` (arms spread sideways, the seed's
/// reference pose).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/mesh.h"
#include "sim/skin.h"

namespace kinsim::sim {

struct HumanKey {
  double t = 0;      // s, strictly increasing over the keys
  std::string pose;  // one of HumanPoseNames()
  /// Extra joint angles (deg) applied on top of the pose in the joint's own frame, as
  /// Rz * Ry * Rx, by joint name (HumanJointNames()).
  std::map<std::string, Eigen::Vector3d> joints_deg;
};

struct HumanSpec {
  double height_m = 1.75;  // head top above the floor, standing
  double girth = 1.0;      // scales every capsule's radius
  /// `sit`: height of the seat the body rests on (m); unset: the height at which the feet
  /// stand flat with the shins upright. A lower seat tilts the shins forward; a higher one lets
  /// the feet hang.
  std::optional<double> seat_m;
  double wave_hz = 1.5;    // `wave`: the forearm's swing (+-30 deg in the frontal plane)
  std::vector<HumanKey> keys;  // at least one
  /// Colours (RGB in [0, 1]) by clothes region (HumanClothesRegions()); a region not named
  /// takes the object's material colour. Empty: the material's colour all over.
  std::map<std::string, Eigen::Vector3f> clothes;
};

/// open (arms spread), stand (arms down), fold_arms, sit, wave (right arm raised, forearm swinging).
const std::vector<std::string>& HumanPoseNames();
/// pelvis, spine, chest, neck, head, {l,r}_{shoulder,elbow,wrist,hip,knee,ankle}.
const std::vector<std::string>& HumanJointNames();

/// The regions clothes colour: skin (head, neck, forearms, hands), shirt (abdomen, chest,
/// upper arms: short sleeves), trousers (pelvis, thighs, shins), shoes (feet).
const std::vector<std::string>& HumanClothesRegions();
/// Per vertex of the human's mesh (its one part), the colour of its body part's region in
/// `clothes`, `fallback` for a region not there.
std::vector<Eigen::Vector3f> HumanVertexColors(const Skin& skin, const std::map<std::string, Eigen::Vector3f>& clothes,
                                               const Eigen::Vector3f& fallback);

/// Per vertex of the human's mesh (its one part), 1 where its body part is in the `skin` region
/// (head, neck, forearms, hands), else 0: the ground truth's skin of a dressed human.
std::vector<uint8_t> HumanSkinVertices(const Skin& skin);

/// The human's skin and, in `mesh`, its mesh posed at time 0 (one part). Throws InputError naming
/// an unknown pose or joint.
Skin MakeHuman(const HumanSpec& spec, Mesh* mesh);

/// Height of the seat `spec`'s body rests on when it sits with its feet flat on the floor and
/// its shins upright (the lowest point of its pelvis and thighs; spec.seat_m is ignored), m.
double HumanSeatHeight(const HumanSpec& spec);

}  // namespace kinsim::sim

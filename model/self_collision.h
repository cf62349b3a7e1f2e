// self_collision.h: contact between the model's own segments, as external loads for the forward
// dynamics (the paper's simulator computed collisions between body parts).
// Every segment is a set of capsules: one per piece of its outline polyline (Segment::geometry,
// what the viewer draws), all of the segment's radius (calcSegmentRadius). Two capsules that
// overlap by δ = r_a + r_b − d (d between their axes' closest points) push apart along that line
// with a penalty force f = k δ (1 + c δ̇), never pulling: a spring whose damping grows with δ so
// the force starts from zero at touch (the linear form of Hunt & Crossley 1975), applied equal and
// opposite to both segments at the middle of the overlap.
// Pairs that never collide: segments carried by the same Simbody body (welded), a segment and its
// parent across a joint (they meet at the joint by construction), and pairs whose capsules are
// one inside the other at any of the reference postures given, deeper than half the thinner
// radius (neighbouring vertebrae, fingers, the scapula on the thorax: their outlines meet where
// the model's soft tissue is, so a force there would only hold the posture apart). A capsule pair
// that only grazes at a reference posture keeps that overlap (plus 1 mm) as an allowance: it
// pushes once pressed in deeper, so there is no force at the reference postures and pressing the
// two together still pushes. Broad phase: a bounding sphere per segment, sorted along the axis over
// which the spheres spread most (sweep and prune), so only segments whose spheres overlap reach the
// capsule test. Units N, m, s.
#pragma once

#include "model/dynamics.h"

#include <utility>
#include <vector>

namespace sinew {

/** The capsule radius of a segment: a cylinder of water with its mass over its outline's length,
 * within 4 mm (fingers) and 7 cm (trunk); 1 cm without an outline. */
double calcSegmentRadius(const Segment& segment);

/** Contact material. k: the cursor's largest pull (300 N, server/live.h) presses a hand at most
 * 1 cm into the body; c as the foot-floor contact's dissipation (model/ground_contact.h). */
struct SelfCollisionParameters {
  double stiffness = 3e4;    ///< k, N/m
  double dissipation = 2.0;  ///< c, s/m
  /** Segments lighter than this have no capsules (wholebody: the phalanges, metacarpals and
   * small foot bones; the carpus, toes and heel keep theirs): on 3e4 N/m a 10 g phalanx rings at
   * 280 Hz, which would make a hand brushing the thigh the stiffest part of the system (three
   * times the CVODES steps of the pushed body in live_bench) for a force that moves nothing. */
  double minimumMass = 0.05;  ///< kg
  /** InputError on a stiffness <= 0, a dissipation or minimum mass < 0 (or not finite). */
  void validate() const;
};

/** One overlap at the Workspace's state. */
struct SelfContact {
  int segmentA = -1, segmentB = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< ground, the middle of the overlap
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< ground, unit, from B towards A
  double depth = 0.0;                ///< δ, m (> 0), beyond the capsule pair's allowance
  double force = 0.0;                ///< f, N, on A along normal (B gets −f)
  int capsuleA = -1, capsuleB = -1;  ///< which of the segments' capsules
};

class SelfCollision {
 public:
  /** Capsules of every segment with an outline and the pairs that may collide: excluded are
   * those named in the file comment, the reference-overlap ones at each of `postures` (nq each,
   * e.g. the model's default and the posture held). InputError on a posture of the wrong size or
   * bad parameters. */
  SelfCollision(const Model& model, const std::vector<Eigen::VectorXd>& postures,
                const SelfCollisionParameters& parameters = SelfCollisionParameters());

  /** The overlaps at the Workspace's state (after calcKinematics; velocities for δ̇). */
  std::vector<SelfContact> findContacts(const Model& model, const Workspace& ws) const;
  /** The contacts as loads: two per contact (A gets f·n, B −f·n), at the contact point. */
  static void appendLoads(const std::vector<SelfContact>& contacts,
                          std::vector<ExternalLoad>& loads);
  /** Adds the contacts' stiffness and damping along their normals, Jᵀ n ∂f nᵀ J (nu x nu) with J
   * the relative Jacobian of the contact point on A and on B, to K and D (BDF's Newton matrix). */
  void addTerms(const Model& model, const Workspace& ws, const std::vector<SelfContact>& contacts,
                Eigen::MatrixXd& K, Eigen::MatrixXd& D) const;

  int numCapsules() const { return static_cast<int>(m_capsules.size()); }
  /** Segment pairs (a < b) that may collide. */
  int numPairs() const;
  bool mayCollide(int segmentA, int segmentB) const;
  const SelfCollisionParameters& parameters() const { return m_parameters; }

 private:
  struct Capsule {
    int segment;
    Eigen::Vector3d a, b;  // axis end points in the segment frame
    double radius;
  };
  struct Bound {
    Eigen::Vector3d centre;  // segment frame
    double radius;
    int first, count;  // its capsules in m_capsules
  };
  /** Overlaps between the capsules of segments a and b (ground positions in end) beyond their
   * allowance (or all of it, raw); no velocities. */
  void collide(int a, int b, const std::vector<Eigen::Vector3d>& end, bool raw,
               std::vector<SelfContact>& out) const;
  /** Segment pairs whose bounding spheres overlap at the Workspace's pose (sweep and prune). */
  std::vector<std::pair<int, int>> broadPhase(const Workspace& ws) const;

  SelfCollisionParameters m_parameters;
  std::vector<Capsule> m_capsules;
  std::vector<Bound> m_bounds;      // (segments); count 0 without an outline
  std::vector<char> m_may;          // (segments x segments) pairs that may collide
  std::vector<double> m_allowance;  // (capsules x capsules) overlap at the reference postures, m
  int m_ns = 0;
};

}  // namespace sinew

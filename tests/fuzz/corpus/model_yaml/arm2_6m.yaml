# arm2_6m: the paper's planar two-link arm (arm2.yaml) with six muscles: a flexor and an extensor
# at each joint and a bi-articular flexor/extensor pair, as in the classic lumped six-muscle arm.
format: sinew-model-1
name: arm2_6m
description: >
  arm2 (links, masses, inertias, damping, accelerometer and markers copied unchanged from
  arm2.yaml) plus six straight-line muscles with via points, and a massive thorax welded to
  ground that carries the shoulder muscles' origins (welded, so it adds no coordinate and changes
  no joint torque). q = 0 hangs straight down; positive angles rotate about +Z, so with +X forward
  positive shoulder and elbow angles flex. Reference pose: shoulder 45 deg, elbow 90 deg.
sources:
  - "Paper (Super-redundant musculo-skeletal system), Table 1: link lengths 0.280/0.250 m, centres of mass 0.140/0.125 m from the proximal joint, masses 2.05/1.90 kg, damping 3.0 at each joint."
  - "Link inertia about the centre of mass: uniform rod, m*l^2/12 about the axes normal to the link (issue 2); about the link axis a 3 cm radius cylinder, m*r^2/2 (it never enters the planar motion)."
  - "Accelerometer placement (s2, t2) = (0.20, 0.03) m: our choice; t2 != 0 keeps the 2-axis sensor Jacobian regular for elbow angles away from -8.5 and 171.5 degrees."
  - "Six-muscle layout and target moment arms: the two-link six-muscle limb model of J Neurosci 2009;29(40):12606-12616, doi:10.1523/JNEUROSCI.2826-09.2009, Table 1 (PMC2784227): shoulder mono 5.36/-5.36 cm, elbow mono 3.16/-2.67 cm, bi-articular 3.86/-3.88 cm at the shoulder and 4.27/-3.00 cm at the elbow (constant there). Our path points put each straight segment so that at the reference pose the moment arms are 5.37/-5.37, 3.00/-2.80, 3.92/-3.92 and 4.25/-2.96 cm; away from it they vary as a straight line does, with no sign change for shoulder -40..130 deg and elbow -10..165 deg."
  - "Maximum isometric forces, optimal fibre lengths and pennation of the elbow and bi-articular muscles: Holzbaur, Murray & Delp 2005 (Ann Biomed Eng 33:829-840) as used in OpenSim's arm26 model: brachialis 987.26 N / 0.0858 m, triceps lateral head 624.3 N / 0.1138 m / 9 deg, biceps long head 624.3 N / 0.1157 m, triceps long head 798.52 N / 0.134 m / 12 deg. Shoulder flexor: anterior deltoid of Holzbaur et al. 2005, 1142.6 N / 0.0976 m. Shoulder extensor: a lumped posterior deltoid, latissimus and teres major group, 1000 N / 0.10 m (our rounded choice)."
  - "Tendon slack lengths: our choice, so that every fibre is at its optimal length at the reference pose (l_slack = path length - l_opt cos(pennation)). Passive spring: k = F_max / l_opt (the FORMAT.md default) starting where the fibre is 1.2 l_opt long (passive_rest_length = l_slack + 1.2 l_opt cos(pennation)), where Thelen 2003's passive curve reaches 5% of F_max; damper: the FORMAT.md default."
gravity: [0, -9.81, 0]
segments:
  - name: thorax
    mass: 20.0
    com: [-0.10, 0.05, 0]
    inertia: [0.2, 0.2, 0.2]
    geometry: [[0.06, 0.06, 0], [-0.06, 0.06, 0], [-0.06, -0.06, 0], [0.06, -0.06, 0], [0.06, 0.06, 0]]
  - name: upper_arm
    mass: 2.05
    com: [0, -0.140, 0]
    inertia: [0.013393333333, 0.0009225, 0.013393333333]   # 2.05*0.28^2/12; 2.05*0.03^2/2
    geometry: [[0, 0, 0], [0, -0.280, 0]]
  - name: forearm
    mass: 1.90
    com: [0, -0.125, 0]
    inertia: [0.009895833333, 0.000855, 0.009895833333]    # 1.90*0.25^2/12; 1.90*0.03^2/2
    geometry: [[0, 0, 0], [0, -0.250, 0]]
joints:
  - name: thorax_weld
    type: weld
    parent: ground
    child: thorax
  - name: shoulder
    type: pin
    parent: ground
    child: upper_arm
    axes: [[0, 0, 1]]
    coordinates:
      - {name: shoulder, range: [-180, 180], default: 0, damping: 3.0}
  - name: elbow
    type: pin
    parent: upper_arm
    child: forearm
    parent_frame: {position: [0, -0.280, 0]}
    axes: [[0, 0, 1]]
    coordinates:
      - {name: elbow, range: [-10, 170], default: 0, damping: 3.0}
muscles:
  - name: shoulder_flexor
    path:
      - {segment: thorax, position: [0.03, 0.052, 0]}
      - {segment: upper_arm, position: [0.0311, -0.1159, 0]}
    max_isometric_force: 1142.6
    optimal_fiber_length: 0.0976
    tendon_slack_length: 0.0366
    pennation_angle: 0
    passive_rest_length: 0.1537
    group: shoulder_flexors
    source: "Holzbaur et al. 2005, DELT1"
  - name: shoulder_extensor
    path:
      - {segment: thorax, position: [-0.052, -0.03, 0]}
      - {segment: upper_arm, position: [-0.0311, -0.1159, 0]}
    max_isometric_force: 1000
    optimal_fiber_length: 0.1
    tendon_slack_length: 0.0342
    pennation_angle: 0
    passive_rest_length: 0.1542
    group: shoulder_extensors
    source: "lumped DELT3, LAT, TMAJ (our choice)"
  - name: elbow_flexor
    path:
      - {segment: upper_arm, position: [0.0226, -0.152, 0]}
      - {segment: forearm, position: [0.001, -0.03, 0]}
    max_isometric_force: 987.26
    optimal_fiber_length: 0.0858
    tendon_slack_length: 0.0414
    pennation_angle: 0
    passive_rest_length: 0.1444
    group: elbow_flexors
    source: "Holzbaur et al. 2005, BRA"
  - name: elbow_extensor
    path:
      - {segment: upper_arm, position: [-0.0313, -0.1027, 0]}
      - {segment: forearm, position: [-0.0112, 0.0278, 0]}
    max_isometric_force: 624.3
    optimal_fiber_length: 0.1138
    tendon_slack_length: 0.0761
    pennation_angle: 9
    passive_rest_length: 0.2110
    group: elbow_extensors
    source: "Holzbaur et al. 2005, TRIlat"
  - name: biarticular_flexor
    path:
      - {segment: thorax, position: [0.0154, 0.0423, 0]}
      - {segment: upper_arm, position: [0.0338, -0.0725, 0]}
      - {segment: upper_arm, position: [0.0208, -0.1618, 0]}
      - {segment: forearm, position: [0.0015, -0.043, 0]}
    max_isometric_force: 624.3
    optimal_fiber_length: 0.1157
    tendon_slack_length: 0.1851
    pennation_angle: 0
    passive_rest_length: 0.3239
    group: biarticular
    source: "Holzbaur et al. 2005, BIClong"
  - name: biarticular_extensor
    path:
      - {segment: thorax, position: [-0.0408, -0.019, 0]}
      - {segment: upper_arm, position: [-0.0274, -0.0752, 0]}
      - {segment: upper_arm, position: [-0.0208, -0.1618, 0]}
      - {segment: forearm, position: [-0.0124, 0.0306, 0]}
    max_isometric_force: 798.52
    optimal_fiber_length: 0.134
    tendon_slack_length: 0.1785
    pennation_angle: 12
    passive_rest_length: 0.3358
    group: biarticular
    source: "Holzbaur et al. 2005, TRIlong"
sensors:
  accelerometers:
    - name: acc_forearm
      segment: forearm
      position: [0.03, -0.20, 0]     # (t2, -s2): eq. (1) with s2 = 0.20 m along the link, t2 = 0.03 m across
      orientation: [0, 0, 0]
      axes: [x, y]
      noise: 0.05
  markers:
    - {name: shoulder, segment: upper_arm, position: [0, 0, 0]}
    - {name: elbow, segment: forearm, position: [0, 0, 0]}
    - {name: wrist, segment: forearm, position: [0, -0.250, 0]}

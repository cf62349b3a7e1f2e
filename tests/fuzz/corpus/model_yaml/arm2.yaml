# arm2: the paper's planar two-link arm (section 5, Table 1 and eq. (1)).
format: sinew-model-1
name: arm2
description: >
  Planar two-link arm in the vertical X-Y plane, gravity along -Y. q = 0 hangs straight down;
  positive angles rotate about +Z, so the accelerometer of eq. (1) sits at
  X = l1 sin q1 + s2 sin(q1+q2) + t2 cos(q1+q2), Y = -l1 cos q1 - s2 cos(q1+q2) + t2 sin(q1+q2).
sources:
  - "Paper (Super-redundant musculo-skeletal system), Table 1: link lengths 0.280/0.250 m, centres of mass 0.140/0.125 m from the proximal joint, masses 2.05/1.90 kg, damping 3.0 at each joint."
  - "Link inertia about the centre of mass: uniform rod, m*l^2/12 about the axes normal to the link (issue 2); about the link axis a 3 cm radius cylinder, m*r^2/2 (it never enters the planar motion)."
  - "Accelerometer placement (s2, t2) = (0.20, 0.03) m: our choice; t2 != 0 keeps the 2-axis sensor Jacobian regular for elbow angles away from -8.5 and 171.5 degrees."
gravity: [0, -9.81, 0]
segments:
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

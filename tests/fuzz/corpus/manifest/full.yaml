format: sinew-trial-1
name: fuzz_seed
description: every key of a manifest, naming the files in corpus/manifest_files
model: arm26
coordinates: coordinates.mot
markers: markers.trc
external_loads:
  - name: hand
    file: loads.sto
    segment: r_ulna_radius_hand
    force: [fx, fy, fz]
    point: [px, py, pz]
    force_expressed_in: ground
emg:
  file: emg.sto
  channels:
    bic: [BIClong, BICshort]
    tri: TRIlong
time_range: [0, 1]

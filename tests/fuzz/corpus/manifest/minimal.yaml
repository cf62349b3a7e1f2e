format: sinew-trial-1
name: m
coordinates: coordinates.mot

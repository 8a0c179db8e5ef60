# Paper Table 1: a 150 cc/rev automotive A/C compressor, frictionless plate (delta = 1), lambda = 1.
# Values with units, converted to SI on reading.
name: Table 1, frictionless plate
mG: 500 g
rho: 1.5e-4           # kg*m^2 (a plain number is SI)
r: 35 mm
lambda: 1.0
delta: 1
c: 0.2 N*m*s/rad
k: 2 N*m/rad
theta_bar: 20 deg
operating:
  omega_min: 0 rpm
  omega_max: 1500 rpm
  theta_min: 0 deg
  theta_max: 30 deg

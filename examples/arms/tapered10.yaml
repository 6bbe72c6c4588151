# A 10-joint arm whose links taper from 1.0 to 0.6 (in steps of 0.4/9, to 4 decimals), 30 deg limits.
n: 10
lengths: [1.0, 0.9556, 0.9111, 0.8667, 0.8222, 0.7778, 0.7333, 0.6889, 0.6444, 0.6]
twist_deg: 9
beta_limits_deg: [-30, 30]    # one [lo, hi] for all joints; or one pair per joint
gamma_limits_deg: [-30, 30]
link_radius: 0.12             # 0.2 of the shortest link

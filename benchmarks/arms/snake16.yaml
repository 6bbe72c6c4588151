# A 16-joint arm of the paper's links: unit links, 9 deg twist, +/-25 deg limits.
n: 16
length: 1.0
twist_deg: 9
limit_deg: 25
link_radius: 0.2

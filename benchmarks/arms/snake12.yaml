# A 12-joint arm of the paper's links (the issue's n = 12 benchmark arm): unit links, 9 deg twist, +/-25 deg.
n: 12
length: 1.0
twist_deg: 9
limit_deg: 25
link_radius: 0.2

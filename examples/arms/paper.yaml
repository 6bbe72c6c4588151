# The arm of Lou et al. 2021, Section 4 (the same as gsj_core.Chain.paper()).
n: 5               # universal joints (2n = 10 DOF)
length: 1.0        # every link
twist_deg: 9       # constant twist alpha of every link about its own axis
limit_deg: 25      # |beta|, |gamma| <= 25 deg at every joint (a box, not a cone)
link_radius: 0.2   # envelope radius delta of every link (Eq. 16)

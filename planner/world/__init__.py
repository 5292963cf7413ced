"""The world the arm moves in: the tip's paths (:mod:`.paths`), polygon obstacles and the
links' clearance from them (:mod:`.obstacles`, :mod:`.hull`, :mod:`.certify`), on planar
geometry (:mod:`.geometry`). Tasks refer to paths; constraints and checks measure against
obstacles."""

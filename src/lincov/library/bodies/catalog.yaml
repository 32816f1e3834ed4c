# The lincov body catalog (LANGUAGE.md section 4), written in the language
# itself. A mission names a body (`earth: {}`) and every field below is its
# default; a mission may override any field (`earth: {radius: 6378 km}`).
#
# Conventions (read these before using the numbers):
# - One set of inertial axes for every mission: the ICRF / EME2000 equator
#   and equinox (docs/SEMANTICS.md "Bodies"). The planets' elements (Standish)
#   and the Moon's (Meeus) are given to the ecliptic and equinox of J2000 and
#   say so with `axes: ecliptic`: lincov turns them into the equatorial axes
#   by the obliquity 84381.406 arcsec (IAU 2006).
# - Rotation vectors lie along each body's IAU north pole at J2000 (Archinal
#   et al. 2018, Tables 1-2: alpha0, delta0 in ICRF), of length the WGCCRE
#   prime-meridian rate; computed by scripts/make_catalog_elements.py. A
#   negative rate (Venus, Uranus) points the vector to the IAU south pole.
#   The body-fixed frame has z along the rotation vector and x along the node
#   of its equator on the ICRF equator at t = 0 (docs/SEMANTICS.md): the
#   prime meridians are not those of the IAU (W0 is not modelled). The
#   Earth's pole is the ICRF z axis (IAU: delta0 = 90 deg at J2000).
# - flattening: 0 (a sphere) for every catalog body, the Earth included, so
#   that the thesis's numbers and every existing mission keep theirs; write
#   `flattening: 0.0033528106647474805` (WGS-84, 1/298.257223563; NIMA TR8350.2)
#   for geodetic Earth sites (examples/lunar does).
# - gravity: point_mass by default for every body; `gravity: j2` in a
#   mission uses the j2 below, referred to this file's radius, and
#   `gravity: zonal` the zonal terms J2..J6 given (the Earth's J3..J6 only).
# - GM values are those of the JPL DE440 ephemeris, Park et al. (2021),
#   "The JPL Planetary and Lunar Ephemerides DE440 and DE441", AJ 161:105.
#   For Mars and the giant planets DE440 gives the GM of the planet's system
#   (planet + moons); those values are used here.
# - Radii are equatorial radii of Archinal et al. (2018), "Report of the IAU
#   Working Group on Cartographic Coordinates and Rotational Elements: 2015"
#   (IAU WGCCRE), Celest. Mech. Dyn. Astr. 130:22, unless stated otherwise.
# - Rotation rates are the WGCCRE prime-meridian rates Wdot (deg/day) of
#   Archinal et al. (2018), converted to rad/s by
#   scripts/make_catalog_elements.py (Earth: IERS Conventions 2010).
# - Planet orbits: JPL approximate mean elements at J2000 (E. M. Standish,
#   "Keplerian Elements for Approximate Positions of the Major Planets", JPL
#   SSD, Table 1); argp = long. perihelion - long. node and the true anomaly
#   from the mean longitude by Kepler's equation, in
#   scripts/make_catalog_elements.py. 1 au = 149597870700 m (IAU 2012 B2).
# - atmosphere_height is the height above `radius` that blocks a line of
#   sight (thesis 2.1.1). It is a modelling choice, not a physical constant;
#   each value says why it was chosen. The thesis's own Earth (25 km) is an
#   override in examples/shuttle/mission.yaml.
lincov: 1

bodies:
  sun:
    mu: 132712440041.279419 km^3/s^2      # DE440 GM_sun (Park et al. 2021)
    radius: 695700 km                     # IAU 2015 Resolution B3 nominal solar radius
    atmosphere_height: 0 km               # modelling choice: photosphere taken as opaque sphere
    # pole (alpha0, delta0) = (286.13, 63.87) deg, IAU WGCCRE 2015; WGCCRE Wdot = 14.1844 deg/day (Carrington)
    rotation: "[3.50583094e-07, -1.21224099e-06, 2.57248466e-06] rad/s"
    j2: 2.2e-7                            # solar J2 fitted in DE440 (Park et al. 2021), rounded
    gravity: point_mass
    # the Sun is the root of the catalog's central_body tree: no orbit

  mercury:
    mu: 22031.868551 km^3/s^2             # DE440 (Park et al. 2021)
    radius: 2440.53 km                    # IAU WGCCRE 2015 (Archinal et al. 2018)
    atmosphere_height: 0 km               # no atmosphere to speak of
    # pole (alpha0, delta0) = (281.0103, 61.4155) deg, IAU WGCCRE 2015; WGCCRE Wdot = 6.1385108 deg/day
    rotation: "[1.13309790e-07, -5.82369371e-07, 1.08887187e-06] rad/s"
    j2: 5.03e-5                           # MESSENGER, Mazarico et al. (2014) JGR Planets 119 (normalized C20 -2.25e-5)
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 0.38709927 au
      e: 0.20563593
      i: 7.00497902 deg
      raan: 48.33076593 deg
      argp: 29.12703 deg
      nu: 176.49286 deg

  venus:
    mu: 324858.592 km^3/s^2               # DE440 (Park et al. 2021)
    radius: 6051.8 km                     # IAU WGCCRE 2015 (Archinal et al. 2018)
    atmosphere_height: 70 km              # modelling choice: top of the upper cloud deck, about 70 km
    # pole (alpha0, delta0) = (272.76, 67.16) deg, IAU WGCCRE 2015; WGCCRE Wdot = -1.4813688 deg/day (retrograde)
    rotation: "[-5.59313160e-09, 1.16019900e-07, -2.75781861e-07] rad/s"
    j2: 4.458e-6                          # NASA GSFC Venus Fact Sheet (Williams), from Magellan/PVO gravity
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 0.72333566 au
      e: 0.00677672
      i: 3.39467605 deg
      raan: 76.67984255 deg
      argp: 54.92262 deg
      nu: 50.97801 deg

  earth:
    mu: 398600.435507 km^3/s^2            # DE440 GM_earth (Park et al. 2021)
    radius: 6378.1366 km                  # IAU WGCCRE 2015 (Archinal et al. 2018); WGS 84 gives 6378.137 km
    atmosphere_height: 100 km             # modelling choice: the Karman line (FAI convention)
    rotation: "[0, 0, 7.292115e-5] rad/s"   # IERS Conventions (2010), Table 1.1, nominal mean angular velocity
    j2: 1.08263e-3                        # JGM-3 J2 = 1.08263e-3 (Tapley et al. 1996, JGR 101)
    # J3..J6 for `gravity: zonal`: EGM2008 (Pavlis et al. 2012, JGR 117, B04406), fully normalized
    # C30 = 9.57161207093473e-7, C40 = 5.39965866638991e-7, C50 = 6.86702913736681e-8,
    # C60 = -1.49953927978527e-7 at reference radius 6378136.3 m, turned into J_n =
    # -sqrt(2n+1) C_n0 (Kaula normalization) and referred to this radius: J_n (6378136.3/6378136.6)^n
    j3: -2.53241016e-6
    j4: -1.61989730e-6
    j5: -2.27753537e-7
    j6: 5.40666424e-7
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000: Earth-Moon barycentre
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 1.00000261 au
      e: 0.01671123
      i: 0 deg                            # Standish: -0.00001531 deg, rounded to the ecliptic itself
      raan: 0 deg
      argp: 102.93768 deg                 # = longitude of perihelion, since i = 0 and raan = 0
      nu: 357.44250 deg

  mars:
    mu: 42828.375816 km^3/s^2             # DE440 Mars system (Park et al. 2021)
    radius: 3396.19 km                    # IAU WGCCRE 2015 (Archinal et al. 2018)
    atmosphere_height: 125 km             # modelling choice: conventional Mars entry-interface altitude
    # pole (alpha0, delta0) = (317.269202, 54.432516) deg, IAU WGCCRE 2015; WGCCRE Wdot = 350.89198226 deg/day
    rotation: "[3.02850767e-05, -2.79764202e-05, 5.76577625e-05] rad/s"
    j2: 1.96045e-3                        # NASA GSFC Mars Fact Sheet (Williams)
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 1.52371034 au
      e: 0.09339410
      i: 1.84969142 deg
      raan: 49.55953891 deg
      argp: 286.49683 deg
      nu: 23.37724 deg

  jupiter:
    mu: 126712764.1 km^3/s^2              # DE440 Jupiter system (Park et al. 2021)
    radius: 71492 km                      # IAU WGCCRE 2015 (1 bar level)
    atmosphere_height: 0 km               # modelling choice: the 1 bar radius is the opaque sphere
    # pole (alpha0, delta0) = (268.056595, 64.495303) deg, IAU WGCCRE 2015; WGCCRE Wdot = 870.536 deg/day (System III)
    rotation: "[-2.56783285e-06, -7.56762273e-05, 1.58716335e-04] rad/s"
    j2: 1.4697e-2                         # Juno, Iess et al. (2018) Nature 555:220, reference radius 71492 km
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 5.20288700 au
      e: 0.04838624
      i: 1.30439695 deg
      raan: 100.47390909 deg
      argp: 274.25457 deg
      nu: 21.64613 deg

  saturn:
    mu: 37940584.8418 km^3/s^2            # DE440 Saturn system (Park et al. 2021)
    radius: 60268 km                      # IAU WGCCRE 2015 (1 bar level)
    atmosphere_height: 0 km               # modelling choice: the 1 bar radius is the opaque sphere
    # pole (alpha0, delta0) = (40.589, 83.537) deg, IAU WGCCRE 2015; WGCCRE Wdot = 810.7939024 deg/day
    rotation: "[1.40001496e-05, 1.19949179e-05, 1.62744096e-04] rad/s"
    # Cassini Grand Finale, Iess et al. (2019) Science 364: J2 = 16290.573e-6 at
    # reference radius 60330 km, referred to 60268 km: J2 * (60330/60268)^2
    j2: 1.63241e-2
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 9.53667594 au
      e: 0.05386179
      i: 2.48599187 deg
      raan: 113.66242448 deg
      argp: 338.93645 deg
      nu: 312.96104 deg

  uranus:
    mu: 5794556.4 km^3/s^2                # DE440 Uranus system (Park et al. 2021)
    radius: 25559 km                      # IAU WGCCRE 2015 (1 bar level)
    atmosphere_height: 0 km               # modelling choice: the 1 bar radius is the opaque sphere
    # pole (alpha0, delta0) = (257.311, -15.175) deg, IAU WGCCRE 2015; WGCCRE Wdot = -501.1600928 deg/day (retrograde)
    rotation: "[2.14622431e-05, 9.53208086e-05, 2.65006669e-05] rad/s"
    j2: 3.5107e-3                         # Jacobson (2014) AJ 148:76, reference radius 25559 km
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 19.18916464 au
      e: 0.04725744
      i: 0.77263783 deg
      raan: 74.01692503 deg
      argp: 96.93735 deg
      nu: 145.44690 deg

  neptune:
    mu: 6836527.10058 km^3/s^2            # DE440 Neptune system (Park et al. 2021)
    radius: 24764 km                      # IAU WGCCRE 2015 (1 bar level)
    atmosphere_height: 0 km               # modelling choice: the 1 bar radius is the opaque sphere
    # pole (alpha0, delta0) = (299.3337, 42.9504 (with the N terms at J2000)) deg, IAU WGCCRE 2015; WGCCRE Wdot = 536.3128492 deg/day
    rotation: "[3.88475525e-05, -6.91301085e-05, 7.38178351e-05] rad/s"
    # Jacobson (2009) AJ 137:4322: J2 = 3408.428e-6 at reference radius
    # 25225 km, referred to 24764 km: J2 * (25225/24764)^2
    j2: 3.5365e-3
    gravity: point_mass
    orbit:                                # Standish Table 1, J2000
      axes: ecliptic                    # Standish's elements are ecliptic and equinox of J2000
      central_body: sun
      a: 30.06992276 au
      e: 0.00859048
      i: 1.77004347 deg
      raan: 131.78422574 deg
      argp: 273.18054 deg
      nu: 258.94789 deg

  moon:
    mu: 4902.800118 km^3/s^2              # DE440 (Park et al. 2021)
    radius: 1737.4 km                     # IAU WGCCRE 2015 mean radius (Archinal et al. 2018)
    atmosphere_height: 0 km               # no atmosphere
    # pole (alpha0, delta0) = (266.8577, 65.6411 (with the E1..E13 terms at J2000)) deg, IAU WGCCRE 2015; WGCCRE Wdot = 13.17635815 deg/day (synchronous)
    rotation: "[-6.01774884e-08, -1.09617009e-06, 2.42475438e-06] rad/s"
    j2: 2.03e-4                           # GRAIL, Konopliv et al. (2013) JGR Planets 118 (ref. radius 1738 km), 3 figures
    gravity: point_mass
    orbit:                                # mean elements at J2000 to the ecliptic
      axes: ecliptic                    # Meeus's mean elements are to the ecliptic of date J2000
      central_body: earth
      a: 384400 km                        # mean distance, NASA GSFC Moon Fact Sheet
      e: 0.0549                           # NASA GSFC Moon Fact Sheet
      i: 5.145 deg                        # to the ecliptic, NASA GSFC Moon Fact Sheet
      raan: 125.0445479 deg               # Meeus (1998) ch. 47, mean node at J2000
      argp: 318.30870 deg                 # perigee longitude 83.3532465 - node (Meeus ch. 47)
      nu: 139.20444 deg                   # from mean longitude 218.3164477 (Meeus ch. 47), Kepler's equation

# Muscle-model geometry and material constants (Waters & Frisbie 1995, section 5.1, Figure 1).
# Hand-written; read through synth.model.spec.load_muscle_model, which validates every key.
#
# Units: millimetres, seconds, grams (so forces are g*mm/s^2).  x points to the image right,
# y points UP, the origin is the mouth centre at rest (midpoint of the inner lip points).
# Scale convention: the rest mouth width (corner to corner) is 50 mm.  A face's own seven points
# replace the rest heights below (the model is "fitted to the dimensions of the facial image").
format: musclemouth-muscle-model
version: 1
rest_width_mm: 50.0
segments: 8                      # orbicularis segments per band (even, so a node sits on the midline)

rest_shape:                      # defaults, used when no face/track supplies its seven points
  corner_height_mm: 0.0          # commissure height above the centre
  upper_vermilion_mm: 5.0        # upper_outer above upper_inner at the midline
  lower_vermilion_mm: 9.0        # lower_inner above lower_outer at the midline
  chin_depth_mm: 39.0            # chin (menton) below the centre
  vermilion_profile: 0.6         # row height across the mouth: h * (1 - s^2)^profile, s in [-1, 1]

tissue:
  # Lumped tissue per mm of row length.  Masses and stiffnesses are given per length so that the
  # network's behaviour does not change with `segments` (the paper: geometry independent of resolution).
  density_g_per_mm: 0.1
  # Anchor springs tie every orbicularis node to the skull (upper band, corners) or the jaw (lower
  # band) with zero rest length: the skin and deeper tissue around the mouth.
  anchor_stiffness_per_mm: 600.0
  # The upper lip is held much more firmly than the lower: it is tied to the nose and the
  # philtrum and rests on the upper incisors, and it does not ride on the jaw.  Without this a
  # bilabial closure shoves the upper lip up, and on every step into P the upper lip first sags
  # and is then pushed back, passing its final position (tests/test_dynamics.py, overshoot).
  upper_anchor_factor: 3.0
  # Fraction of a lower-band node's anchor that rides on the jaw, by |s| (0 at the midline, 1 at the
  # corner), linearly interpolated.  The lower lip follows the jaw; the corners mostly stay on the skull.
  lower_anchor_jaw_share: [[0.0, 1.0], [0.75, 0.85], [1.0, 0.35]]
  # Axial rigidity (stiffness x length) of the band springs.  Rows are in series along the lip,
  # so their rigidity is per spring; rungs and diagonal braces are in parallel along it, so
  # theirs is per mm of lip (a rung or brace gets this times its segment width, 50/segments mm).
  row_rigidity: 60000.0
  rung_rigidity_per_mm: 9600.0   # 60000 per rung at 8 segments
  brace_rigidity_per_mm: 4800.0  # 30000 per brace at 8 segments

damping:
  # Rayleigh damping, so every mode has damping ratio >= 1 at every posture (section 4: the skin
  # neither oscillates nor overshoots).  Per-node damping (eq. 3) alone, gamma = alpha*m, gives
  # ratio alpha/(2*omega), which falls below 1 for the stiff modes; dashpots on every spring,
  # beta times its tangent stiffness, add beta*omega/2, which rises with omega.  With
  # alpha*beta >= 1 no mode is underdamped: every ratio is at least sqrt(alpha*beta) = 1.10.
  # See synth.model.modes.posture_damping_ratios and docs/model.md (Dynamics).
  node_per_s: 110.0              # alpha
  spring_s: 0.011                # beta
  # The transverse dashpot, as a fraction of beta: 1 damps the prestress (geometric) stiffness
  # k (1 - l0/l) of stretched springs too; 0 (an axial dashpot only) leaves modes at the fitted
  # visemes at ratios 0.81-0.99 (B 0.81; EY, TH, P 0.82-0.83), as muscle tension stretches springs.
  transverse_fraction: 1.0

contact:
  # Penalty spring per mm of lip length that stops the inner upper and inner lower rows crossing.
  stiffness_per_mm: 6000.0

jaw:
  mass_g: 120.0
  # Critically damped second-order jaw: natural frequency chosen so the jaw reaches 90 % of a step
  # in ~55 ms, fast enough for the jaw to rise from an open vowel within a bilabial closure.
  natural_frequency_rad_s: 100.0
  # 16 mm, not more: beyond it, with a side's muscles at the joint limit (synth.core.controls.
  # MAX_SIDE_ACTIVATION), a corner can be pulled down past the upper lip and fold a surface cell.
  range_mm: [0.0, 16.0]

muscles:
  # Radial muscles: the paper's three parameters (attachment arc on the orbicularis oris, length,
  # direction).  Given for the image-right muscle; the image-left one is its mirror image.
  # direction_deg is counter-clockwise from +x (y up).  The origin is the arc's rest centroid plus
  # length * direction; it sits on the skull, or on the jaw for muscles of the lower half.
  # attach.s is the arc (signed s of the image-right muscle, -1 left corner .. 1 right corner; an
  # arc may cross the midline), a uniform line load lumped on each node by the arc's length
  # inside the node's cell (half of it for a node outside the arc), so the force and its point
  # of action do not change with `segments` (docs/model.md, Resolution).  The arcs are the
  # cells of the nodes the muscles were set on at 8 segments, which they load as before.
  # Each muscle is a fan of springs from the origin to its attachment nodes with rest length
  # (1 - max_contraction) * L and stiffness u * stiffness (shared among the nodes): relaxed, it
  # exerts nothing; contracted by u it pulls with u * stiffness * max_contraction * L at rest.
  # Stiffnesses were set so that a full contraction moves its attachment by 3-6 mm, the range of
  # the GRID speaker's lip excursions.
  levator_labii_superioris:
    attach: {row: upper_outer, s: [0.125, 0.625]}
    length_mm: 24.0
    direction_deg: 95.0
    origin: skull
    stiffness: 40000.0
    max_contraction: 0.35
  zygomaticus_major:
    attach: {row: corner}
    length_mm: 45.0
    direction_deg: 38.0
    origin: skull
    stiffness: 9000.0
    max_contraction: 0.25
  levator_anguli_oris:
    attach: {row: corner}
    length_mm: 22.0
    direction_deg: 82.0
    origin: skull
    stiffness: 6000.0
    max_contraction: 0.3
  risorius:
    attach: {row: corner}
    length_mm: 35.0
    direction_deg: -4.0
    origin: skull
    stiffness: 14000.0
    max_contraction: 0.3
  buccinator:
    attach: {row: corner_band, s: [0.625, 1.0]}
    length_mm: 30.0
    direction_deg: 2.0
    origin: skull
    stiffness: 14000.0
    max_contraction: 0.25
  depressor_anguli_oris:
    attach: {row: corner}
    length_mm: 28.0
    direction_deg: -72.0
    origin: jaw
    stiffness: 6000.0
    max_contraction: 0.3
  depressor_labii_inferioris:
    attach: {row: lower_outer, s: [0.125, 0.625]}
    length_mm: 22.0
    direction_deg: -80.0
    origin: jaw
    stiffness: 15000.0
    max_contraction: 0.35
  mentalis:
    # In 2-D the mentalis' net action is to lift (and evert) the lower lip by bunching the chin
    # skin; its line of action on the lower band therefore points up, with the origin on the jaw.
    attach: {row: lower_outer, s: [-0.125, 0.375]}
    length_mm: 16.0
    direction_deg: 90.0
    origin: jaw
    stiffness: 7000.0
    max_contraction: 0.35

orbicularis_oris:
  # Sphincter: contracting a section (upper/lower x left/right) shortens its row springs, which
  # narrows and rounds the mouth.  The outer (peripheral) rows shorten more than the inner
  # (marginal) rows: a curved outer row that shortens flattens towards the corners, pressing
  # the upper lip down and the lower lip up, which is the sphincter's closing action.
  inner_max_contraction: 0.5
  outer_max_contraction: 0.6
  # The marginal part (pars marginalis, speech control orbicularis_marginalis) draws the lip
  # margins together: per mm of lip, a tension of u * marginal_tension between the inner upper
  # and inner lower rows, nearly independent of the gap (a spring slack marginal_slack past
  # contact); the contact constraint holds the lips once they touch.  It is what closes the
  # lips against an open jaw: GRID s1 makes its P B M closures with the jaw 3-4 mm open and
  # the upper lip 2-2.5 mm down, which no radial muscle or band contraction reaches.
  # Tension: at u = 0.5 it closes the lips against about 8 mm of jaw opening and at u = 1
  # against the whole range, 16 mm (tests/test_contact.py).  It is set by the fitted visemes
  # (say-fit --build-visemes): at 5000 the fit could not close the fitted P B M on the
  # speaker's rest shape (0.42 / 0.73 / 0.31 mm open with the marginalis saturated at 1), and
  # at 10000 a smile (0.6) parted the fitted B by 0.48 mm (tests/test_fidelity.py); at 15000
  # all close with the marginalis at 0.7-0.8, leaving the schedules' press room to act.
  # More tension pulls the upper lip down harder while the jaw is still rising on a step into a
  # closure (the overshoot check in tests/test_dynamics.py).
  marginal_tension_per_mm: 15000.0
  marginal_slack_mm: 100.0

coupling:
  # Coupling quadrilaterals (section 5.2).  Two sets: the upper set covers the upper band up to a
  # fixed ring below the nose; the lower set covers the lower band, the chin skin (which rides on
  # the jaw) and a fixed ring below the chin.  The lip line is extended laterally to a fixed cheek
  # column so no quad is degenerate at the corners.
  cheek_offset_mm: 15.0          # fixed lateral column, beyond each corner
  corner_pad_mm: 2.0             # lattice points above/below each corner that move with it
  upper_boundary_mm: 14.0        # fixed ring above the lip line
  chin_lateral_rise_mm: 12.0     # the chin ring rises by this much at the corner columns
  chin_jaw_share: [[0.0, 1.0], [1.0, 0.8], [1.6, 0.35]]   # by |x| / half-width
  lower_boundary_below_chin_mm: 26.0   # room for the chin to travel over the neck at full opening

dynamics:
  # Scales of the hand-set mechanics above and the activation time constants
  # (synth.model.spec.apply_dynamics; synth.core.controls.activation_rise, rise while the command
  # is above the activation, fall while below).  `say-fit --identify-dynamics` identifies them on
  # the GRID fitting set (docs/fitting.md, "Dynamics identified from motion") and writes this
  # section; the values here are the hand-set ones it was measured against (the identified ones
  # lose width r and 6 of 54 dev bilabial closures, so they are not the default).
  mass_scale: 1.0
  node_damping_scale: 1.0
  spring_damping_scale: 1.0
  tissue_stiffness_scale: 1.0
  muscle_stiffness_scale: 1.0
  jaw_frequency_scale: 1.0
  activation_rise_s: 0.03
  activation_fall_s: 0.03
  jaw_rise_s: 0.01
  jaw_fall_s: 0.01
  provenance:
    command: hand-set
    data: none
    objective: none
    score: null

# The record of every modelling and fitting choice: what was chosen, against what, on which
# figure and on which set.  Hand-maintained (edit it when a choice is made or remade); read and
# validated by synth.fitting.choices.load_choices; docs/fidelity.md#where-each-choice-was-made
# shows it as a table.
#
# set: fitting (the 200 fitting utterances of split.yaml), fitting-subset (a named part of
# them), cv (cross-validation over fitting folds), dev (the 40 utterances split.yaml calls
# heldout, or data that includes them, such as all 240), hand-set (by hand, against a stated
# check with no speaker data, or not recorded), literature.
format: musclemouth-choices
version: 1
choices:
- id: split
  choice: The fitting / dev split of GRID s1
  value: '200 fitting, 40 dev: sorted ids, every 6th (index % 6 == 0) is dev'
  alternatives: []
  figure: 'none: a fixed rule'
  set: hand-set
  where: data/grid_s1/split.yaml; synth.fitting.split.split_ids
  note: The 40 are called heldout in split.yaml and were used for the choices marked dev below, so they
    are a development set, not a test set.
- id: alignment-method
  choice: Phone alignment of the GRID words
  value: speaker HMMs trained on the fitting audio, started from DTW
  alternatives:
  - DTW of espeak-ng's rendition
  - durations proportional to espeak-ng's
  figure: least-squares ceiling r outer / lower lip 0.823 / 0.838 (HMM) against 0.803 / 0.820 (DTW) on
    the 40 dev; bilabial closure within 40 ms 75.5 / 74.2 / 68.2 % on all 240
  set: dev
  where: synth.fitting.phone_hmm; docs/fitting.md#phone-alignment; data/grid_s1/phones/README.md
  note: The HMMs are trained on the fitting utterances only; the choice between methods was scored on
    dev (ceiling) and on all 240 (align_check).
- id: hmm-band
  choice: HMM re-segmentation band around the DTW intervals
  value: 200 ms (phone_hmm.DEFAULT_BAND_S)
  alternatives:
  - 60 ms
  - 120 ms
  - 400 ms
  figure: ceiling outer r 0.815 / 0.818 / 0.820 / 0.819 for 60 / 120 / 200 / 400 ms on the 40 dev
  set: dev
  where: synth.fitting.phone_hmm (module notes)
- id: hmm-states
  choice: HMM state densities and features
  value: one Gaussian per state; MFCCs + deltas + accelerations
  alternatives:
  - four Gaussians per state
  - no accelerations
  figure: ceiling outer r 0.816 (four Gaussians), 0.820 (no accelerations) against 0.824 on the 40 dev
  set: dev
  where: synth.fitting.phone_hmm (module notes)
- id: dtw-margin
  choice: Context each side of a word given to the DTW
  value: 30 ms (align.DEFAULT_MARGIN_S)
  alternatives:
  - 0 ms
  - 50 ms
  figure: 'bench/align_check.py --sweep, 318 P/B/M tokens: closure within 40 ms 73.3 / 74.2 / 74.5 %,
    AUC 0.703 / 0.701 / 0.697 for 0 / 30 / 50 ms'
  set: dev
  where: synth.fitting.align.DEFAULT_MARGIN_S
  note: All 240 utterances (fitting and dev); the middle value, the differences being a few tokens.
- id: dtw-band
  choice: Sakoe-Chiba band of the DTW
  value: 60 ms (align.DEFAULT_BAND_S)
  alternatives:
  - 20 ms
  - 30 ms
  - 100 ms
  - no band
  figure: 'the same sweep: 72.3 / 73.9 / 74.2 / 73.6 / 73.6 % closure within 40 ms for 20 / 30 / 60 /
    100 ms / none'
  set: dev
  where: synth.fitting.align.DEFAULT_BAND_S
  note: All 240 utterances (fitting and dev).
- id: rest-source
  choice: Where the rest pose of an utterance is taken
  value: the trailing silence
  alternatives:
  - the leading silence
  - both
  figure: rest inner aperture over 1.5 mm in 21 of 240 utterances from the leading silence, 2 from the
    trailing one
  set: dev
  where: synth.fitting.tracks; docs/fitting.md#tracks
  note: All 240 utterances (fitting and dev).
- id: rest-guards
  choice: Silence frames near speech that are not rest
  value: onset guard 0.30 s, offset guard 0.12 s
  alternatives: []
  figure: median inner aperture against time from the acoustic onset / offset over the 240 utterances
  set: dev
  where: synth.fitting.rest.DEFAULT_ONSET_GUARD_S, DEFAULT_OFFSET_GUARD_S
  note: All 240 utterances (fitting and dev).
- id: rest-width
  choice: Pixels to model mm
  value: the rest mouth width is 50 mm
  alternatives: []
  figure: a convention
  set: hand-set
  where: docs/fitting.md#tracks; docs/model.md#geometry
- id: frame-ridge
  choice: Pull of the per-frame fits towards the rest vector
  value: 0.3 mm per unit range squared
  alternatives:
  - '0'
  - 0.1 mm
  - 1 mm
  figure: 'bench/fit_speed.py static fits: +0.010 mm residual, summed control level 3.4 -> 1.6, frame-to-frame
    change -27 % against no ridge'
  set: dev
  where: synth.fitting.search.DEFAULT_REGULARISATION_MM
  note: On bbaf2n (a dev utterance), lbid2n and pgid4n (fitting).
- id: frame-tolerances
  choice: Nelder-Mead tolerances of the per-frame fits
  value: the SearchOptions defaults (about 300 evaluations a frame)
  alternatives:
  - xatol 1e-3, fatol 1e-4 mm (about 1700 evaluations)
  figure: mean residual within 0.002 mm of the tight tolerances
  set: dev
  where: synth.fitting.search.SearchOptions
  note: On bbaf2n (dev) and pgid4n (fitting).
- id: experiment-budget
  choice: Budget of the experiment's per-frame dynamic fits (drive a)
  value: 200 evaluations, no restart, warm start
  alternatives:
  - 80 evaluations
  - regularisation 0
  figure: point RMSE 0.804 / 0.716 mm with 80 / 200 on bbaf2n's first 40 frames; 1.097 mm with 80 over
    the dev set; no ridge 0.852 / 0.746 mm
  set: dev
  where: synth.fitting.experiment.HELDOUT_SEARCH
- id: key-aggregate
  choice: How tokens become one key posture per phoneme
  value: 'trajectory: the key motions that best reproduce every valid fitting frame through the lagged
    dominance blend'
  alternatives:
  - per-token median of the target frames (build_visemes(aggregate='median'))
  figure: argued (a target frame is already pulled towards its neighbours); no figure of the comparison
    is recorded, and drive (b) of the experiment does better with the median table (2.27 mm, dev)
  set: hand-set
  where: synth.fitting.build (AGGREGATES); docs/fitting.md#the-viseme-build
- id: key-ridge
  choice: Ridge of the trajectory keys towards the target-frame medians
  value: 2 frames' worth of squared error
  alternatives: []
  figure: 'argued: small beside a phoneme''s ~100 tokens, large beside a rare one'
  set: hand-set
  where: synth.fitting.targets.TRAJECTORY_RIDGE
- id: viseme-ridge
  choice: Ridge of the viseme fits
  value: 0.3 mm, as the per-frame fits
  alternatives:
  - 1.0 mm
  figure: the fitted P, B, M 1.19 / 1.48 / 0.53 mm open at 0.3 against 1.50 / 1.75 / 1.14 mm at 1.0 (on
    the fitting set's median rest shape)
  set: fitting
  where: synth.fitting.build.VISEME_REGULARISATION_MM
- id: contact-weights
  choice: Point weights of a viseme fit whose target lips are in contact
  value: inner lips 4 times
  alternatives:
  - '1'
  - '10'
  figure: P 1.03 mm open at weight 1, 0.42 mm at 4, no closer at 10
  set: fitting
  where: synth.fitting.build.CONTACT_POINT_WEIGHTS
- id: critical-targets
  choice: Target of the critical P B M F V
  value: the median of their constriction frames, put in contact when within the tracker's noise (0.66
    mm)
  alternatives:
  - the trajectory keys
  figure: the tracker's noise (0.5 px)
  set: hand-set
  where: docs/fitting.md#the-viseme-build
- id: synthesis-rounds
  choice: Rounds of analysis by synthesis through the model
  value: one
  alternatives:
  - none
  - two
  figure: outer r 0.832 -> 0.839 with one round on the 40 dev; a second round 0.840 against 0.842 (scratch,
    corrections from 100 fitting utterances, scored on dev)
  set: dev
  where: synth.fitting.build._corrected_fits; docs/fitting.md#the-viseme-build
- id: keys-after-shifts
  choice: Correct the keys again after the boundary-shift correction
  value: 'yes'
  alternatives:
  - 'no'
  figure: outer r 0.846 against 0.845 (scratch run, dev)
  set: dev
  where: synth.fitting.build (the keys once more)
- id: boundary-shifts
  choice: 'Articulatory timing: one shift per pair of viseme classes'
  value: fitted on the 200 fitting utterances
  alternatives:
  - acoustic boundaries
  figure: 'the shift values: coordinate descent per fitting utterance; their use raised the model''s outer
    r 0.782 -> 0.799 on the 40 dev'
  set: fitting
  where: synth.fitting.boundary_shifts.fit_boundary_shifts; docs/fidelity.md#articulatory-timing
  note: The values are fitted on the fitting set; the decision to use them was made on dev.
- id: shift-share
  choice: Largest move of a boundary, as a share of either neighbouring phone
  value: '0.45'
  alternatives:
  - '0.3'
  - '0.4'
  - '0.5'
  - unlimited
  figure: ceiling outer r 0.843 / 0.845 / 0.847 / 0.850 for 0.3 / 0.4 / 0.5 / unlimited on the 40 dev;
    0.45 keeps a tenth of every phone
  set: dev
  where: synth.articulation.boundaries.MAX_SHIFT_FRACTION
- id: shift-shrink
  choice: Shrinkage of a class pair's shift towards 0
  value: 2 tokens
  alternatives:
  - '0'
  - '5'
  - '20'
  figure: ceiling r 0.849 / 0.848 / 0.847 / 0.841 for 0 / 2 / 5 / 20 on the 40 dev
  set: dev
  where: synth.fitting.boundary_shifts.BOUNDARY_SHRINK_TOKENS
  note: 0 scored best; 2 was kept so that pairs seen once or twice do not carry the tracker's noise.
- id: shift-steps
  choice: Moves tried per boundary
  value: -80 to +80 ms (10 steps), two sweeps
  alternatives:
  - finer steps
  - a third sweep
  figure: ceiling outer r changed by under 0.001 on the 40 dev
  set: dev
  where: synth.fitting.boundary_shifts.BOUNDARY_STEPS_S
- id: shift-rounds
  choice: Rounds of the shift fit (keys refitted on the moved boundaries)
  value: '2'
  alternatives: []
  figure: not recorded
  set: hand-set
  where: synth.fitting.boundary_shifts.BOUNDARY_ROUNDS
- id: shift-probes
  choice: 'Boundary-shift correction through the model: probes and rounds'
  value: -40, -20, +20, +40 ms; one round
  alternatives:
  - a second round
  - a second round of probes of +-20, 40, 60 ms from the built table
  figure: one round raised outer r 0.839 -> 0.849 on the 40 dev; a second +0.0006 (scratch); the second
    probe round 0.8488 against 0.8494
  set: dev
  where: synth.fitting.boundary_shifts.SHIFT_PROBES_S, SHIFT_CORRECTION_ROUNDS; docs/fitting.md#the-viseme-build
- id: shift-min-tokens
  choice: Least tokens for a class pair to be corrected through the model
  value: '5'
  alternatives: []
  figure: 'argued: fewer is fitting those tokens'' noise'
  set: hand-set
  where: synth.fitting.boundary_shifts.SHIFT_CORRECTION_MIN_TOKENS
- id: refine-use
  choice: The refinement in control space on the packaged table
  value: one damped Gauss-Newton step
  alternatives:
  - none
  figure: outer r 0.849 -> 0.851 and RMSE(d) 1.711 -> 1.704 mm on the 40 dev
  set: dev
  where: synth.fitting.refine; docs/fitting.md#refinement-in-control-space
- id: refine-objective
  choice: Objective of the refinement
  value: the seven points plus 2 times the lip measures
  alternatives:
  - the seven points alone
  - the lip measures alone
  figure: outer r / RMSE 0.873 / 1.94 against 0.872 / 1.98 (points alone); measures alone lose the width
    (r 0.51 -> 0.0) and 4-5 of 86 closures
  set: fitting-subset
  where: synth.fitting.refine.REFINE_MEASURE_WEIGHT
  note: Every third fitting utterance.
- id: refine-damping
  choice: Levenberg-Marquardt damping of the refinement
  value: 3 times the diagonal
  alternatives:
  - '1'
  figure: damping 1 scored 0.874 against 0.873 (every third fitting utterance) but left the T of 'stew'
    4.2 % narrower than that of 'steep', below the test's 5 %
  set: hand-set
  where: synth.fitting.refine.REFINE_DAMPING
  note: Decided by the anticipation check of tests/test_fidelity.py against the fitting-subset's preference.
- id: refine-ridge
  choice: Ridge holding the refined vectors to the built ones
  value: 2 times each control's mean diagonal
  alternatives:
  - none
  - '0.3'
  - '0.5'
  - '1'
  - a capped step
  - the joint limit
  figure: worst class-to-class step 1.51 / 1.18 / 1.01 / 0.96 x the allowance at 0.3 / 0.5 / 1 / 2; without
    it 3.7 x (dev outer r 0.852, rejected)
  set: hand-set
  where: synth.fitting.refine.REFINE_PRIOR
  note: The smallest tried that meets the step-overshoot check of tests/test_dynamics.py; 0.871 / 1.94
    mm on every third fitting utterance.
- id: refine-every
  choice: Fitting utterances simulated by the refinement
  value: every second
  alternatives: []
  figure: run time
  set: hand-set
  where: synth.fitting.refine.REFINE_EVERY
- id: default-model
  choice: The default coarticulation model
  value: dominance
  alternatives:
  - inertia
  - keyframe
  figure: outer r 0.851 / 0.72 / 0.69 and lower lip 0.853 / 0.68 / 0.67 on the 40 dev (bench/fidelity.py)
  set: dev
  where: synth.articulation.coarticulation.DEFAULT_MODEL; docs/fidelity.md#fidelity-against-grid-s1
- id: dominance-form
  choice: The blending function
  value: Cohen & Massaro (1993) dominance alpha exp(-theta |tau|^c)
  alternatives: []
  figure: the literature
  set: literature
  where: synth.articulation.coarticulation
- id: dominance-rates
  choice: Dominance rates and exponent
  value: anticipatory 6.5/s, carry-over 22/s, c = 0.75
  alternatives:
  - plain exponential blends
  - 8.0 / 39 / 0.96 (bench/ceiling.py --fit-blend with the holds)
  figure: 'outer r of least-squares keys per phoneme through the blend; the refit with the holds finds
    r 0.828 against 0.826: the optimum is flat'
  set: fitting
  where: synth.articulation.coarticulation.Params.theta_*; docs/fidelity.md#coarticulation-models
- id: dominance-alphas
  choice: Dominance alphas per phoneme group and control group
  value: the Params table (lingual lips 0.05, vowel 0.5, ...)
  alternatives:
  - alphas fitted per group on the fitting set
  figure: 'the fitted alphas: proxy r 0.856 but the model 0.830 with 8 of 54 bilabials open on the 40
    dev'
  set: hand-set
  where: synth.articulation.coarticulation.Params.alpha_lips, alpha_jaw; docs/fidelity.md#negative-results
  note: The values are set by hand; the fitted alternative was rejected on dev.
- id: silence-dominance
  choice: The lip dominance of silence
  value: '0.3'
  alternatives:
  - 0.15 to 1.0
  figure: at best equal (dev)
  set: dev
  where: synth.articulation.coarticulation.Params.alpha_lips; docs/fidelity.md#negative-results
- id: sharper-dominance
  choice: Sharper dominance functions for the drive
  value: not used
  alternatives:
  - sharper functions
  figure: gain too little to keep (no figure recorded)
  set: dev
  where: docs/fidelity.md#negative-results
  note: No figure or set is recorded; counted as dev, as the other negative results there are dev figures.
- id: critical-phones
  choice: Which phonemes must reach their lip target
  value: P B M F V
  alternatives: []
  figure: 'Waters & Frisbie, section 1: it is critical that the lips close'
  set: literature
  where: synth.articulation.coarticulation.CRITICAL
- id: critical-hold
  choice: Critical phones own the lips and the jaw until their release
  value: on (Params.critical_hold)
  alternatives:
  - only dominant
  figure: a closure that is only dominant is pulled open by its vowels; what the hold adds is measured
    in docs/fidelity.md#what-each-closure-aid-adds (dev)
  set: hand-set
  where: synth.articulation.coarticulation.critical_holds
- id: bilabial-extra-lead
  choice: Extra lead of a critical phone's hold
  value: 50 ms
  alternatives: []
  figure: not recorded
  set: hand-set
  where: synth.articulation.coarticulation.Params.bilabial_extra_lead_s
- id: release-lead
  choice: Release commanded before a critical phone's end
  value: 60 ms
  alternatives:
  - 10 ms
  - 20 ms
  - 30 ms
  - 80 ms
  - 50 ms without the press
  figure: outer r 0.834 / 0.843 / 0.848 / 0.850 / 0.857 for (press, lead) 0.35/10, 0.2/20, 0.2/30, 0.1/30,
    0.1/60 ms; 0.1/80 and 0/50 left 2 and 26 of 86 bilabials open
  set: fitting-subset
  where: synth.articulation.coarticulation.Params.release_lead_s
  note: 67 fitting utterances (every third), bench/fidelity.py's evaluate.  On the dev
    set (bench/closure_aids.py, same keys) the 60 ms lead makes the lips part a mean 21.5 ms early;
    with 0 ms +5.9 ms at 0.013 less outer r (docs/fidelity.md#what-each-closure-aid-adds).
- id: release-share
  choice: Cap of the release lead
  value: half the phone
  alternatives:
  - uncapped
  figure: uncapped 0.859 against 0.857 (the 67 fitting utterances), but the 20 ms B of 'bob' at 1.5x the
    rate then stays open
  set: hand-set
  where: synth.articulation.coarticulation.Params.release_share
  note: Decided by the closure check of tests/test_fidelity.py.
- id: bilabial-press
  choice: Marginalis added while a bilabial owns the lips
  value: '+0.3'
  alternatives:
  - '0.1'
  - '0.2'
  - '0.35'
  figure: 0.1 scored 0.857 against 0.853 (the 67 fitting utterances); with a 0.6 smile the lips of 'bob
    bought a map' stay 1.4 / 0.5 / 0 mm apart at 0.1 / 0.2 / 0.3
  set: hand-set
  where: synth.articulation.coarticulation.Params.bilabial_press
  note: Decided by the smile closure check against the fitting-subset's preference.
- id: press-while-owning
  choice: The press acts only while the bilabial owns the lips
  value: 'yes'
  alternatives:
  - the press as part of the bilabial's target, blended into its vowels
  figure: equilibrium of the blend outer r 0.824 with the pressed targets blended, 0.837 with none; the
    release at 10 ms with the blended press 0.799 against 0.832 with both rules, on the 40 dev
  set: dev
  where: synth.articulation.coarticulation.dominance_schedule; docs/fidelity.md#what-the-bilabial-rules-are-worth
- id: response-lag
  choice: Lag of the lips behind the commands in the build's blend
  value: 41 ms, releases included
  alternatives:
  - onsets lagged, releases not
  figure: the model's step responses reach half their change 37-44 ms after the switch
  set: hand-set
  where: synth.fitting.drive.RESPONSE_LAG_S
- id: inertia-jaw-lead
  choice: 'inertia: articulatory lead of the jaw'
  value: 40 ms
  alternatives:
  - 0 ms
  - 80 ms
  figure: best of 0 / 40 / 80 ms by the mean r of outer aperture and lower lip
  set: fitting-subset
  where: synth.articulation.coarticulation.Params.jaw_lead_s
  note: 50 fitting utterances (bench/fidelity.py --fit-params).
- id: inertia-lips-lead
  choice: 'inertia: articulatory lead of the lips'
  value: 40 ms
  alternatives:
  - 0 ms (the search's best)
  figure: 0 ms loses the anticipatory rounding of 'too' against 'tee' (tests/test_fidelity.py)
  set: hand-set
  where: synth.articulation.coarticulation.Params.lips_lead_s
- id: activation-rise
  choice: Activation rise of the muscles and the jaw
  value: 30 ms and 10 ms, the fall equal to the rise (the model file's dynamics section)
  alternatives:
  - none
  - muscles 30 ms with the jaw unfiltered
  - muscles 20 or 50 ms
  - jaw 20 ms
  figure: worst overshoot on steps between the fitted visemes 2.1x / 1.29x / 1.05x or 1.31x / 1.16x the
    allowance against 0.90x
  set: hand-set
  where: synth.articulation.coarticulation.Params.activation_rise_s, jaw_rise_s; docs/model.md#activation-rise
- id: activation-rise-20ms
  choice: Not the faster 20 ms rise
  value: 30 ms kept
  alternatives:
  - 20 ms with the table rebuilt for it
  figure: outer r 0.8492 against 0.8494 (without the refinement) on the 40 dev; another build gains 0.002
    but overshoots AA -> P by 1.39x
  set: dev
  where: docs/fidelity.md#negative-results
- id: key-split
  choice: Keys fitted as one blend of the six lip points (lip weights) and the chin (jaw weights)
  value: kept
  alternatives:
  - a lip part by the lip weights plus a jaw opening by the jaw weights
  figure: the proxy's outer r 0.844 -> 0.848, the model's 0.849 -> 0.847 on the 40 dev
  set: dev
  where: docs/fidelity.md#negative-results
- id: silence-keys
  choice: No inhalation key in the leading silence
  value: sil = rest
  alternatives:
  - an inhalation key
  - the leading silence as a key of its own
  figure: ceiling -0.001 on the 40 dev
  set: dev
  where: docs/fidelity.md#negative-results
- id: extra-regressors
  choice: No per-phone energy or duration regressors in the keys
  value: not used
  alternatives:
  - audio energy
  - duration
  figure: ceiling +0.001 to +0.004 on the 40 dev
  set: dev
  where: docs/fidelity.md#negative-results
- id: expression-press
  choice: Press and hold while speaking through an expression
  value: +0.3 at full load; full load at a total weight of 0.3
  alternatives:
  - pressing harder alone (0.6)
  - load in proportion to the weight
  figure: open P, B, M of tests/test_fidelity.py's phrases at 1x and 1.5x under smile, pucker, sneer,
    frown
  set: hand-set
  where: synth.articulation.coarticulation.for_expression; docs/fidelity.md#expressions
- id: marginalis
  choice: A marginal part of the orbicularis oris that presses the lip margins
  value: added (departure from the paper)
  alternatives:
  - radial muscles and band contraction only
  figure: GRID s1 closes P B M with the jaw 3-4 mm open and the upper lip 2-2.5 mm down, which nothing
    else reaches
  set: fitting
  where: synth/model_data/muscle_model.yaml; docs/model.md#geometry
- id: marginal-tension
  choice: Tension of the marginalis per mm of lip
  value: '15000'
  alternatives:
  - '5000'
  - '10000'
  figure: at 5000 the fitted P B M stay 0.42 / 0.73 / 0.31 mm open on the speaker's rest shape; at 10000
    a 0.6 smile parts the fitted B by 0.48 mm
  set: fitting
  where: synth/model_data/muscle_model.yaml (orbicularis_oris.marginal_tension_per_mm)
- id: damping
  choice: Rayleigh-like damping (per node plus a dashpot on every spring, across it as well as along)
  value: every mode overdamped at every posture (ratio >= sqrt(alpha beta) = 1.10; damping.transverse_fraction
    1)
  alternatives:
  - per-node damping alone
  - axial dashpots only (transverse_fraction 0)
  figure: with axial dashpots only 38 of 40 phonemes' equilibria have a mode below ratio 1 (B 0.81); with
    the transverse dashpot every one is >= 1.10, dev width r 0.5163 to 0.5148, other measures within 0.0001
  set: hand-set
  where: synth/model_data/muscle_model.yaml (damping); docs/model.md#dynamics
- id: mechanics
  choice: Masses, damping and activation time constants
  value: per mm of lip, set by hand (the model file's dynamics section at scale 1, rise = fall)
  alternatives:
  - 'identified by say-fit --identify-dynamics (12 fitting utterances, visemes fixed): mass x2, muscle
    fall 15 ms, jaw rise 1 ms, jaw fall 20 ms'
  figure: the identified values lower the fitting-set objective 3.637 to 3.577 mm^2 (all 200) but on dev
    cost width r 0.516 to 0.493 and 6 of 54 closures (outer 0.851 to 0.853)
  set: dev
  where: synth/model_data/muscle_model.yaml (dynamics); docs/fitting.md#dynamics-identified-from-motion
  note: The objective sees only outer aperture and lower lip; the rejection was made on dev figures.
- id: jaw-dynamics
  choice: 'Jaw: critically damped second order'
  value: 100 rad/s (90 % of a step in ~55 ms)
  alternatives: []
  figure: fast enough to rise from an open vowel within a bilabial closure
  set: hand-set
  where: synth/model_data/muscle_model.yaml (jaw)
- id: jaw-range
  choice: Jaw range
  value: 0 to 16 mm
  alternatives:
  - more
  figure: beyond it a corner at the joint limit folds a surface cell
  set: hand-set
  where: synth/model_data/muscle_model.yaml (jaw.range_mm)
- id: joint-limit
  choice: Summed muscle activation per side
  value: at most 2.0
  alternatives: []
  figure: no inner-contour crossing or fold (hypothesis test)
  set: hand-set
  where: synth.core.controls.ControlSpace.limit_full; docs/model.md#lip-contact-and-the-joint-limit
- id: integrator
  choice: Integrator
  value: ROS2 (L-stable Rosenbrock)
  alternatives:
  - forward Euler (the paper's)
  figure: stable at any frame rate; Euler needs ~1.1 ms sub-steps
  set: hand-set
  where: synth.model.dynamics; docs/model.md#dynamics
- id: segments
  choice: Segments of the orbicularis bands the table is fitted at
  value: '8'
  alternatives:
  - '4'
  - '6'
  - '12'
  - '16'
  figure: not chosen by a figure; with rungs, braces and muscle loads per mm of lip every fitted P B M
    closes at 4-16 segments and AA stays within 2 % of 8 (tests/test_resolution.py)
  set: hand-set
  where: --segments
- id: pause-durations
  choice: Pause durations at 175 wpm
  value: short 0.25 s, long 0.5 s
  alternatives:
  - espeak-ng's 0.15 / 0.30 s
  figure: the usual pauses of read English (0.2-0.4 s at clause breaks, 0.4-0.8 s between sentences)
  set: literature
  where: synth.speech.text
- id: r-vowel-share
  choice: Share of a merged r-coloured vowel given to the vowel; share of a vowel given to a final zero-length
    L/R
  value: 0.7; 0.2
  alternatives: []
  figure: espeak-ng 1.52 en-us durations at 175 wpm
  set: hand-set
  where: synth.speech.tts.R_VOWEL_FRACTION, LIQUID_FRACTION
- id: outside-share
  choice: Share of a radial muscle's load on a node just outside its arc
  value: '0.5 (synth.model.geometry OUTSIDE_SHARE)'
  alternatives:
  - '0'
  - '1'
  figure: 'against 8 segments on the fitted table: with 1 the IY upper lip at 4 segments is 2.0 mm off; with
    0 the AA aperture at 4 segments is 9.6 % low'
  set: hand-set
  where: synth/model/geometry.py; docs/model.md#resolution
- id: band-rigidity-per-mm
  choice: Rung and brace rigidity per mm of lip (was per spring)
  value: 9600 and 4800 per mm, times the segment width
  alternatives:
  - per spring (the bands' transverse stiffness doubled as the segments halved)
  figure: identical network at 8 segments; unpressed P at 16 segments 2.01 mm open per spring, 0.33 mm per
    mm (with the muscle loads)
  set: hand-set
  where: synth/model_data/muscle_model.yaml (tissue); docs/model.md#resolution
- id: ablation-budget
  choice: The ablation's key-fitting budget, the same for every arm
  value: ridge least squares through the arm's own weights, vectors fitted to the postures, one
    correction round through the arm's own model; 100 of the 200 fitting utterances
  alternatives:
  - the packaged table's full build (reported as an extra row)
  figure: not chosen by a figure; the 100 for compute
  set: fitting-subset
  where: synth.fitting.ablation.fit_arms; docs/fidelity.md#what-the-physics-adds-the-ablation
- id: ablation-lag
  choice: The equilibrium-plus-lag arm's time constants
  value: one per point group, 0-200 ms in 5 ms steps, symmetric (lower lip and chin 45, upper outer 20,
    inner 40, corners 35 ms)
  alternatives:
  - separate rise and fall (not tried)
  figure: least squared error of each group's measure on the fitting subset
  set: fitting-subset
  where: synth.fitting.ablation.fit_lag
- id: ablation-lagged-postures
  choice: "The postures arm with the blend 41 ms late (4')"
  value: added beside arm 4 (the plain blend)
  alternatives:
  - arm 4 alone
  figure: arm 4 was 0.07 r behind on the dev table
  set: dev
  where: synth.fitting.arms (lagged_postures); docs/fidelity.md#what-the-physics-adds-the-ablation
- id: identify-budget
  choice: The dynamics identification's search
  value: coordinate search, 26 evaluations on 12 fitting utterances (every 16th), confirmed on all 200
  alternatives:
  - 40 evaluations on 24 (the command's default)
  figure: not chosen by a figure; cut for compute
  set: fitting-subset
  where: synth.fitting.identify; docs/fitting.md#dynamics-identified-from-motion
- id: identify-objective
  choice: The dynamics identification's objective in the alternation
  value: "measures: squared error of outer and inner aperture, width and lower-lip height per valid frame,
    plus 100 x each P, B, M's squared excess of its least inner aperture (100 fps) over 0.3 mm
    (synth.fitting.identify.CLOSURE_WEIGHT)"
  alternatives:
  - "lips: outer aperture and lower lip only (the command's default)"
  - all seven points
  figure: "not chosen by a figure of its own: the lips objective's identified point cost width r
    0.516 to 0.493 and 6 of 54 closures on dev (see mechanics); the weight is set by hand so that one
    bilabial 1 mm open costs about a tenth of an utterance's squared error"
  set: dev
  where: synth.fitting.identify (OBJECTIVES, CLOSURE_WEIGHT); docs/fitting.md#dynamics-identified-from-motion
  note: The motive is a dev observation; the search itself runs on fitting utterances only.
- id: identify-feasibility
  choice: Which candidates of the identification are feasible
  value: every mode's damping ratio >= 1 at rest and at the equilibrium of every key of the table held fixed
  alternatives:
  - at rest only (write_dynamics' check)
  figure: "none: the model's rule (docs/model.md); with the packaged table the smallest key ratio is
    within 0.3 % of the rest ratio (1.100 against 1.103)"
  set: hand-set
  where: synth.fitting.identify.Objective.feasible, keys_damping_ratio
- id: alternation-budget
  choice: The alternation's per-round fits and cross-validation
  value: "2 folds of the 200 fitting utterances (split.folds); per round and fold the identification
    on 6 of the fold's 100 fitting utterances, 12 evaluations (curvature on fold 1), then the keys by the
    ablation's arm-1 budget (ridge LSQ, static vectors, one correction round through the round's
    dynamics), not the full build"
  alternatives:
  - 5 folds
  - the full viseme build and refinement per round (15-21 min + 7-9 min per fold)
  figure: not chosen by a figure; cut for compute (about 30 min per round on the shared machine)
  set: hand-set
  where: synth.fitting.alternate; bench/alternate.py
- id: alternation-result
  choice: Whether the dynamics identified by the alternation replace the hand-set ones
  value: not adopted; the model file keeps the hand-set dynamics
  alternatives:
  - "round 1 (both folds): activation rise 60 ms, jaw rise 5 ms (fold 1 also activation fall 15 ms)"
  figure: "2-fold CV over the 200 fitting utterances, arm-1 keys refitted per round: outer / lower lip / width
    r 0.860 / 0.860 / 0.513, 264/264 closed (round 0) against 0.861 / 0.861 / 0.521, 242/264 (round 1);
    the round moved outer r by 0.001 < 0.002, so the alternation stopped"
  set: cv
  where: synth.fitting.alternate; bench/alternate.py; docs/fitting.md#dynamics-identified-from-motion
  note: Rejected for the 22 closures lost (a goal); the dev rows of bench/alternate.py --dev were only reported.

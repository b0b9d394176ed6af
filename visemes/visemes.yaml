# Viseme table fitted to GRID s1 lip tracks (issue 3); regenerate with the command in
# generated_by, never edit by hand.  Read through synth.articulation.visemes.load_visemes.
format: musclemouth-visemes
version: 2
generated_by: say-fit --build-visemes ../shared/data/grid_s1 --out visemes/ --workers 2 && say-fit --refine-visemes visemes/visemes.yaml
  --out visemes/ --workers 2
generated_on: '2026-12-18'
segments: 8
split:
  rule: ids sorted; index i (0-based) held out when i % 6 == 0, fitted otherwise
  n_fitting: 200
  n_heldout: 40
alignments: data/grid_s1/phones
fit:
  target_frame: 'consonants: min inner aperture (the constriction); vowels: max summed distance of the seven points from the
    utterance''s rest'
  aggregate: the key motions from rest that best reproduce every valid frame of the fitting set through the dominance blend
    (least squares, ridge towards the target-frame medians); added to the fitting set's median rest and fitted once (synth.fitting.static.fit_static)
  blend:
    theta_anticipatory_per_s: 6.5
    theta_carryover_per_s: 22.0
    exponent: 0.75
    lips_lead_s: 0.04
    jaw_lead_s: 0.04
    response_lag_s: 0.041
    bilabial_extra_lead_s: 0.05
    release_lead_s: 0.06
    release_share: 0.5
    ridge: 2.0
    fixed: P B M F V keep their target-frame medians (the constriction)
  synthesis_correction: 'then one round of analysis by synthesis: the model driven by the fitted vectors through the default
    coarticulation over the fitting set, per-phoneme corrections of the key postures fitted to its error through the blend
    (P B M F V unchanged), and the vectors fitted again to their postures plus the corrections; residual_mm is to that target'
  residual_mm: mean point distance of the fitted posture from that target
  token_spread_mm: median over tokens of their mean point distance from the median target
  max_tokens_per_phoneme: null
  control_refinement: 'then one Gauss-Newton step in control space (say-fit --refine-visemes; synth.fitting.refine.refine_visemes):
    the model driven by the table through the default coarticulation over every second fitting utterance, its sensitivity
    to each control measured by moving that control of every refined phoneme at once (0.05 activation, 1.0 mm of jaw) and
    shared among the phonemes by their dominance weights, and the step that best lowers the seven points'' squared error plus
    2.0 times the lip measures'' (outer aperture, lower-lip height), damped by 3.0 times the normal matrix''s diagonal, held
    to the built vectors by a ridge of 2.0 times each control''s mean diagonal, and kept within the controls'' bounds; P B
    M F V and sil unchanged, borrowed vectors copied again; residual_mm is the posture fit''s, before this step'
boundary_shifts:
  method: 'per (left, right) viseme class: the mean over the fitting set''s boundaries of the lip-fitted boundary minus the
    acoustic one, over tokens + 2 (synth.fitting.boundary_shifts.fit_boundary_shifts; applied by synth.articulation.boundaries)'
  model_correction: 'then analysis by synthesis (after the vectors'' synthesis correction): the model driven by the vectors
    over the fitting set with every other boundary moved by -40, -20, +20, +40 ms; each pair with at least 5 tokens moves
    by the probe that lowers the model''s error near its boundaries most, if any, in each of 1 round(s) (synth.fitting.boundary_shifts.corrected_shifts);
    model_correction_s is the total; the vectors'' synthesis correction is then repeated on these shifts'
  pairs:
    CH E:
      shift_s: 0.0362
      tokens: 9
      model_correction_s: 0.0
    CH FF:
      shift_s: 0.0
      tokens: 2
      model_correction_s: 0.0
    CH SS:
      shift_s: 0.0011
      tokens: 1
      model_correction_s: 0.0
    CH TH:
      shift_s: 0.0
      tokens: 1
      model_correction_s: 0.0
    CH ih:
      shift_s: -0.0007
      tokens: 6
      model_correction_s: -0.04
    CH ou:
      shift_s: -0.02
      tokens: 2
      model_correction_s: 0.0
    DD CH:
      shift_s: 0.0508
      tokens: 3
      model_correction_s: 0.0
    DD DD:
      shift_s: -0.0263
      tokens: 5
      model_correction_s: -0.04
    DD E:
      shift_s: 0.038
      tokens: 18
      model_correction_s: 0.02
    DD FF:
      shift_s: 0.01
      tokens: 2
      model_correction_s: 0.0
    DD PP:
      shift_s: 0.0128
      tokens: 45
      model_correction_s: -0.02
    DD RR:
      shift_s: 0.0003
      tokens: 12
      model_correction_s: 0.0
    DD SS:
      shift_s: -0.0153
      tokens: 6
      model_correction_s: 0.0
    DD aa:
      shift_s: 0.0375
      tokens: 31
      model_correction_s: -0.02
    DD ih:
      shift_s: 0.0139
      tokens: 47
      model_correction_s: -0.02
    DD kk:
      shift_s: 0.0872
      tokens: 19
      model_correction_s: 0.04
    DD nn:
      shift_s: 0.0473
      tokens: 14
      model_correction_s: 0.04
    DD oh:
      shift_s: -0.0025
      tokens: 2
      model_correction_s: 0.0
    DD ou:
      shift_s: 0.0043
      tokens: 59
      model_correction_s: -0.02
    DD sil:
      shift_s: 0.0178
      tokens: 1
      model_correction_s: 0.0
    E CH:
      shift_s: 0.0009
      tokens: 6
      model_correction_s: 0.0
    E DD:
      shift_s: 0.0833
      tokens: 125
      model_correction_s: 0.04
    E E:
      shift_s: 0.0311
      tokens: 1
      model_correction_s: 0.0
    E FF:
      shift_s: 0.0193
      tokens: 35
      model_correction_s: -0.02
    E PP:
      shift_s: 0.0578
      tokens: 19
      model_correction_s: 0.02
    E RR:
      shift_s: -0.0409
      tokens: 13
      model_correction_s: -0.04
    E SS:
      shift_s: 0.0667
      tokens: 69
      model_correction_s: 0.02
    E TH:
      shift_s: 0.0075
      tokens: 2
      model_correction_s: 0.0
    E kk:
      shift_s: 0.0746
      tokens: 18
      model_correction_s: 0.04
    E nn:
      shift_s: 0.0355
      tokens: 68
      model_correction_s: 0.04
    E ou:
      shift_s: -0.0604
      tokens: 15
      model_correction_s: -0.04
    FF DD:
      shift_s: 0.0378
      tokens: 1
      model_correction_s: 0.0
    FF E:
      shift_s: 0.01
      tokens: 1
      model_correction_s: 0.0
    FF FF:
      shift_s: 0.0338
      tokens: 2
      model_correction_s: 0.0
    FF SS:
      shift_s: 0.0163
      tokens: 13
      model_correction_s: -0.04
    FF TH:
      shift_s: 0.0344
      tokens: 1
      model_correction_s: 0.0
    FF aa:
      shift_s: -0.0206
      tokens: 54
      model_correction_s: -0.04
    FF ih:
      shift_s: -0.0136
      tokens: 8
      model_correction_s: -0.02
    FF oh:
      shift_s: 0.0086
      tokens: 22
      model_correction_s: -0.04
    PP DD:
      shift_s: 0.0267
      tokens: 1
      model_correction_s: 0.0
    PP FF:
      shift_s: 0.0037
      tokens: 2
      model_correction_s: 0.0
    PP SS:
      shift_s: 0.0363
      tokens: 2
      model_correction_s: 0.0
    PP aa:
      shift_s: -0.0207
      tokens: 47
      model_correction_s: -0.04
    PP ih:
      shift_s: -0.0344
      tokens: 66
      model_correction_s: -0.04
    PP nn:
      shift_s: -0.0263
      tokens: 144
      model_correction_s: -0.04
    PP ou:
      shift_s: 0.0012
      tokens: 2
      model_correction_s: 0.0
    RR DD:
      shift_s: -0.0044
      tokens: 1
      model_correction_s: 0.0
    RR E:
      shift_s: -0.006
      tokens: 49
      model_correction_s: 0.0
    RR FF:
      shift_s: 0.015
      tokens: 2
      model_correction_s: 0.0
    RR PP:
      shift_s: 0.0029
      tokens: 10
      model_correction_s: -0.02
    RR SS:
      shift_s: 0.0
      tokens: 1
      model_correction_s: 0.0
    RR ih:
      shift_s: -0.02
      tokens: 70
      model_correction_s: -0.04
    RR nn:
      shift_s: -0.0647
      tokens: 15
      model_correction_s: -0.04
    RR oh:
      shift_s: 0.0479
      tokens: 18
      model_correction_s: -0.02
    RR ou:
      shift_s: 0.0363
      tokens: 2
      model_correction_s: 0.0
    SS DD:
      shift_s: 0.0556
      tokens: 1
      model_correction_s: 0.0
    SS E:
      shift_s: 0.0675
      tokens: 76
      model_correction_s: 0.04
    SS FF:
      shift_s: 0.0436
      tokens: 3
      model_correction_s: 0.0
    SS PP:
      shift_s: 0.0173
      tokens: 20
      model_correction_s: -0.04
    SS RR:
      shift_s: -0.0238
      tokens: 13
      model_correction_s: -0.02
    SS SS:
      shift_s: 0.0272
      tokens: 3
      model_correction_s: 0.0
    SS TH:
      shift_s: 0.02
      tokens: 1
      model_correction_s: 0.0
    SS ih:
      shift_s: -0.0168
      tokens: 58
      model_correction_s: -0.02
    SS kk:
      shift_s: 0.0916
      tokens: 13
      model_correction_s: 0.04
    SS nn:
      shift_s: -0.0191
      tokens: 16
      model_correction_s: -0.02
    SS ou:
      shift_s: -0.0218
      tokens: 64
      model_correction_s: 0.0
    SS sil:
      shift_s: 0.1139
      tokens: 46
      model_correction_s: 0.04
    TH CH:
      shift_s: 0.0414
      tokens: 4
      model_correction_s: 0.0
    TH DD:
      shift_s: 0.0172
      tokens: 4
      model_correction_s: 0.0
    TH E:
      shift_s: 0.0604
      tokens: 14
      model_correction_s: 0.04
    TH FF:
      shift_s: 0.0
      tokens: 1
      model_correction_s: 0.0
    TH PP:
      shift_s: 0.0276
      tokens: 5
      model_correction_s: 0.0
    TH RR:
      shift_s: 0.0565
      tokens: 17
      model_correction_s: 0.02
    TH SS:
      shift_s: 0.002
      tokens: 3
      model_correction_s: 0.0
    TH aa:
      shift_s: 0.0163
      tokens: 2
      model_correction_s: 0.0
    TH ih:
      shift_s: 0.0642
      tokens: 5
      model_correction_s: 0.04
    TH kk:
      shift_s: 0.0344
      tokens: 4
      model_correction_s: 0.0
    TH oh:
      shift_s: -0.0075
      tokens: 2
      model_correction_s: 0.0
    TH ou:
      shift_s: 0.0238
      tokens: 2
      model_correction_s: 0.0
    aa CH:
      shift_s: 0.0096
      tokens: 3
      model_correction_s: 0.0
    aa DD:
      shift_s: 0.0233
      tokens: 108
      model_correction_s: 0.0
    aa E:
      shift_s: 0.0957
      tokens: 17
      model_correction_s: 0.02
    aa FF:
      shift_s: 0.0359
      tokens: 24
      model_correction_s: 0.0
    aa PP:
      shift_s: 0.0184
      tokens: 6
      model_correction_s: 0.0
    aa RR:
      shift_s: 0.0329
      tokens: 9
      model_correction_s: 0.02
    aa SS:
      shift_s: -0.0097
      tokens: 10
      model_correction_s: 0.0
    aa TH:
      shift_s: -0.0028
      tokens: 4
      model_correction_s: 0.0
    aa aa:
      shift_s: 0.1654
      tokens: 6
      model_correction_s: 0.04
    aa ih:
      shift_s: 0.0552
      tokens: 4
      model_correction_s: 0.0
    aa kk:
      shift_s: -0.0039
      tokens: 50
      model_correction_s: -0.02
    aa nn:
      shift_s: 0.0552
      tokens: 60
      model_correction_s: 0.04
    aa ou:
      shift_s: 0.0032
      tokens: 3
      model_correction_s: 0.0
    aa sil:
      shift_s: -0.1735
      tokens: 57
      model_correction_s: -0.04
    ih DD:
      shift_s: 0.0256
      tokens: 8
      model_correction_s: 0.04
    ih E:
      shift_s: 0.065
      tokens: 9
      model_correction_s: 0.02
    ih FF:
      shift_s: 0.0217
      tokens: 14
      model_correction_s: 0.0
    ih RR:
      shift_s: 0.0037
      tokens: 18
      model_correction_s: -0.02
    ih SS:
      shift_s: 0.0261
      tokens: 81
      model_correction_s: 0.02
    ih TH:
      shift_s: 0.0126
      tokens: 53
      model_correction_s: 0.0
    ih aa:
      shift_s: 0.0277
      tokens: 8
      model_correction_s: -0.02
    ih kk:
      shift_s: 0.0712
      tokens: 22
      model_correction_s: 0.02
    ih nn:
      shift_s: 0.0261
      tokens: 161
      model_correction_s: 0.0
    ih ou:
      shift_s: -0.0077
      tokens: 21
      model_correction_s: -0.02
    kk E:
      shift_s: 0.0195
      tokens: 56
      model_correction_s: 0.0
    kk RR:
      shift_s: -0.0272
      tokens: 53
      model_correction_s: -0.04
    kk SS:
      shift_s: 0.0318
      tokens: 28
      model_correction_s: 0.02
    kk ih:
      shift_s: 0.0376
      tokens: 8
      model_correction_s: 0.0
    nn CH:
      shift_s: -0.0202
      tokens: 5
      model_correction_s: -0.04
    nn DD:
      shift_s: 0.0225
      tokens: 9
      model_correction_s: -0.04
    nn E:
      shift_s: 0.0108
      tokens: 118
      model_correction_s: 0.0
    nn FF:
      shift_s: -0.0166
      tokens: 8
      model_correction_s: -0.02
    nn PP:
      shift_s: -0.0785
      tokens: 26
      model_correction_s: -0.04
    nn RR:
      shift_s: -0.0803
      tokens: 11
      model_correction_s: -0.04
    nn SS:
      shift_s: 0.0422
      tokens: 40
      model_correction_s: 0.0
    nn aa:
      shift_s: -0.0504
      tokens: 124
      model_correction_s: -0.04
    nn ih:
      shift_s: -0.0129
      tokens: 62
      model_correction_s: -0.02
    nn kk:
      shift_s: 0.0714
      tokens: 19
      model_correction_s: 0.04
    nn nn:
      shift_s: 0.019
      tokens: 1
      model_correction_s: 0.0
    nn oh:
      shift_s: -0.01
      tokens: 2
      model_correction_s: 0.0
    nn ou:
      shift_s: -0.0116
      tokens: 75
      model_correction_s: -0.04
    nn sil:
      shift_s: 0.1126
      tokens: 97
      model_correction_s: 0.04
    oh FF:
      shift_s: 0.0156
      tokens: 3
      model_correction_s: 0.0
    oh PP:
      shift_s: 0.0236
      tokens: 9
      model_correction_s: 0.0
    oh RR:
      shift_s: -0.0064
      tokens: 22
      model_correction_s: 0.0
    oh SS:
      shift_s: -0.0212
      tokens: 3
      model_correction_s: 0.0
    oh nn:
      shift_s: -0.0598
      tokens: 9
      model_correction_s: -0.04
    ou DD:
      shift_s: 0.0511
      tokens: 1
      model_correction_s: 0.0
    ou E:
      shift_s: -0.0012
      tokens: 3
      model_correction_s: 0.0
    ou FF:
      shift_s: 0.0167
      tokens: 4
      model_correction_s: 0.0
    ou PP:
      shift_s: 0.0403
      tokens: 24
      model_correction_s: 0.0
    ou SS:
      shift_s: 0.0156
      tokens: 3
      model_correction_s: 0.0
    ou TH:
      shift_s: 0.0133
      tokens: 1
      model_correction_s: 0.0
    ou aa:
      shift_s: -0.0178
      tokens: 89
      model_correction_s: -0.02
    ou ih:
      shift_s: 0.0268
      tokens: 61
      model_correction_s: 0.0
    ou nn:
      shift_s: 0.0252
      tokens: 59
      model_correction_s: 0.04
    ou ou:
      shift_s: 0.002
      tokens: 9
      model_correction_s: -0.02
    sil PP:
      shift_s: -0.0653
      tokens: 100
      model_correction_s: 0.04
    sil SS:
      shift_s: -0.0143
      tokens: 51
      model_correction_s: 0.0
    sil nn:
      shift_s: 0.1091
      tokens: 50
      model_correction_s: 0.04
visemes:
  AA:
    source: 'fitted: GRID s1 fitting set'
    tokens: 9
    residual_mm: 2.2329
    token_spread_mm: 1.0005
    class: aa
    u:
      levator_labii_superioris: 0.5491
      zygomaticus_major: 0.0527
      risorius: 0.1893
      buccinator: 0.0049
      depressor_anguli_oris: 0.1037
      depressor_labii_inferioris: 0.9947
      jaw_mm: 13.7839
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.5934
    token_spread_mm: 1.3554
    class: aa
    u:
      levator_labii_superioris: 0.0065
      zygomaticus_major: 0.0078
      levator_anguli_oris: 0.0101
      risorius: 0.1598
      buccinator: 0.0101
      depressor_anguli_oris: 0.0939
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.249
      orbicularis_marginalis: 0.058
      jaw_mm: 6.8163
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.7516
    token_spread_mm: 1.5172
    class: aa
    u:
      levator_labii_superioris: 0.7914
      zygomaticus_major: 0.072
      levator_anguli_oris: 0.0003
      risorius: 0.0145
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1269
      jaw_mm: 6.4314
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 1.7812
    token_spread_mm: 1.3083
    class: oh
    u:
      levator_labii_superioris: 0.4131
      depressor_anguli_oris: 0.1641
      depressor_labii_inferioris: 0.9302
      orbicularis_oris: 0.2971
      jaw_mm: 9.2514
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.5576
    token_spread_mm: 1.3836
    class: aa
    u:
      levator_labii_superioris: 0.9534
      zygomaticus_major: 0.1818
      levator_anguli_oris: 0.0057
      risorius: 0.1556
      depressor_labii_inferioris: 0.8488
      orbicularis_oris: 0.0513
      jaw_mm: 6.2912
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 0.9722
    token_spread_mm: 1.439
    class: aa
    u:
      levator_labii_superioris: 0.6771
      zygomaticus_major: 0.0423
      risorius: 0.1899
      buccinator: 0.0059
      depressor_anguli_oris: 0.1171
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0527
      jaw_mm: 12.8746
  B:
    source: 'fitted: GRID s1 fitting set'
    tokens: 151
    residual_mm: 0.7176
    token_spread_mm: 1.0979
    class: PP
    u:
      zygomaticus_major: 0.0859
      levator_anguli_oris: 0.1964
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1247
      orbicularis_marginalis: 0.4682
      jaw_mm: 6.5772
  CH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 6
    residual_mm: 1.0461
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.94
      zygomaticus_major: 0.0049
      levator_anguli_oris: 0.0118
      risorius: 0.2617
      buccinator: 0.0045
      depressor_labii_inferioris: 0.7578
      mentalis: 0.0124
      orbicularis_oris: 0.0034
      orbicularis_marginalis: 0.0042
      jaw_mm: 6.4276
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.3829
    token_spread_mm: 1.7839
    class: DD
    u:
      risorius: 0.2049
      buccinator: 0.0007
      depressor_anguli_oris: 0.6387
      depressor_labii_inferioris: 0.9949
      orbicularis_oris: 0.0395
      orbicularis_marginalis: 0.0831
      jaw_mm: 4.871
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 1.8715
    token_spread_mm: 1.1015
    class: TH
    u:
      levator_labii_superioris: 0.7073
      levator_anguli_oris: 0.0011
      mentalis: 0.3494
      orbicularis_oris: 0.436
      orbicularis_marginalis: 0.0643
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.8812
    token_spread_mm: 1.5656
    class: E
    u:
      levator_labii_superioris: 0.8305
      zygomaticus_major: 0.0623
      levator_anguli_oris: 0.0026
      risorius: 0.1804
      buccinator: 0.0196
      depressor_anguli_oris: 0.0039
      depressor_labii_inferioris: 0.9989
      orbicularis_oris: 0.0226
      jaw_mm: 8.5766
  ER:
    source: class RR from R
    class: RR
    u:
      levator_labii_superioris: 0.0056
      risorius: 0.0044
      buccinator: 0.0032
      depressor_anguli_oris: 0.1192
      depressor_labii_inferioris: 0.6235
      orbicularis_oris: 0.2457
      orbicularis_marginalis: 0.2325
      jaw_mm: 2.3155
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 1.994
    token_spread_mm: 1.2835
    class: E
    u:
      levator_labii_superioris: 0.7939
      zygomaticus_major: 0.4477
      risorius: 0.2046
      buccinator: 0.0485
      depressor_anguli_oris: 0.0088
      depressor_labii_inferioris: 0.8388
      orbicularis_oris: 0.0008
      jaw_mm: 12.275
  F:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4624
    token_spread_mm: 1.3307
    class: FF
    u:
      levator_labii_superioris: 0.7147
      zygomaticus_major: 0.138
      levator_anguli_oris: 0.2188
      orbicularis_oris: 0.0459
      orbicularis_marginalis: 0.0959
      jaw_mm: 2.5577
  G:
    source: 'fitted: GRID s1 fitting set'
    tokens: 101
    residual_mm: 0.7732
    token_spread_mm: 1.6977
    class: kk
    u:
      levator_labii_superioris: 0.7763
      zygomaticus_major: 0.1879
      levator_anguli_oris: 0.0025
      risorius: 0.0118
      buccinator: 0.0044
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0383
      jaw_mm: 2.0046
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.7914
      zygomaticus_major: 0.072
      levator_anguli_oris: 0.0003
      risorius: 0.0145
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1269
      jaw_mm: 6.4314
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 0.9404
    token_spread_mm: 1.568
    class: ih
    u:
      levator_labii_superioris: 0.966
      zygomaticus_major: 0.003
      risorius: 0.206
      buccinator: 0.0172
      depressor_anguli_oris: 0.0451
      depressor_labii_inferioris: 0.9624
      orbicularis_oris: 0.014
      jaw_mm: 7.9288
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 1.0898
    token_spread_mm: 1.2042
    class: ih
    u:
      levator_labii_superioris: 1.0
      zygomaticus_major: 0.1061
      risorius: 0.254
      buccinator: 0.0222
      depressor_anguli_oris: 0.0093
      depressor_labii_inferioris: 0.9005
      orbicularis_oris: 0.014
      jaw_mm: 7.2153
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.8253
    token_spread_mm: 0.8796
    class: CH
    u:
      levator_labii_superioris: 0.6297
      depressor_anguli_oris: 0.3098
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0567
      jaw_mm: 3.936
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 1.633
    token_spread_mm: 1.1197
    class: kk
    u:
      levator_labii_superioris: 0.6212
      zygomaticus_major: 0.5965
      levator_anguli_oris: 0.3369
      risorius: 0.001
      buccinator: 0.0001
      depressor_anguli_oris: 0.0019
      depressor_labii_inferioris: 0.5189
      orbicularis_oris: 0.0055
      jaw_mm: 5.6079
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 2.2998
    token_spread_mm: 1.6154
    class: nn
    u:
      zygomaticus_major: 0.0018
      levator_anguli_oris: 0.001
      risorius: 0.0026
      buccinator: 0.0131
      depressor_anguli_oris: 0.0987
      depressor_labii_inferioris: 0.0402
      mentalis: 0.0416
      orbicularis_oris: 0.6784
      orbicularis_marginalis: 0.3748
      jaw_mm: 6.8677
  M:
    source: 'fitted: GRID s1 fitting set'
    tokens: 7
    residual_mm: 0.5726
    token_spread_mm: 1.1185
    class: PP
    u:
      zygomaticus_major: 0.0545
      levator_anguli_oris: 0.0401
      buccinator: 0.0003
      depressor_labii_inferioris: 0.8498
      orbicularis_oris: 0.1826
      orbicularis_marginalis: 0.2747
      jaw_mm: 3.3435
  N:
    source: 'fitted: GRID s1 fitting set'
    tokens: 394
    residual_mm: 0.2689
    token_spread_mm: 1.6954
    class: nn
    u:
      levator_labii_superioris: 0.0297
      zygomaticus_major: 0.0115
      levator_anguli_oris: 0.0591
      risorius: 0.005
      buccinator: 0.0067
      depressor_labii_inferioris: 0.0505
      orbicularis_marginalis: 0.1385
      jaw_mm: 3.0289
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.6212
      zygomaticus_major: 0.5965
      levator_anguli_oris: 0.3369
      risorius: 0.001
      buccinator: 0.0001
      depressor_anguli_oris: 0.0019
      depressor_labii_inferioris: 0.5189
      orbicularis_oris: 0.0055
      jaw_mm: 5.6079
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.6578
    token_spread_mm: 1.1775
    class: oh
    u:
      levator_labii_superioris: 0.7429
      zygomaticus_major: 0.0005
      risorius: 0.1269
      buccinator: 0.0096
      depressor_anguli_oris: 0.2852
      depressor_labii_inferioris: 0.6756
      orbicularis_oris: 0.1627
      jaw_mm: 5.4494
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.7429
      zygomaticus_major: 0.0005
      risorius: 0.1269
      buccinator: 0.0096
      depressor_anguli_oris: 0.2852
      depressor_labii_inferioris: 0.6756
      orbicularis_oris: 0.1627
      jaw_mm: 5.4494
  P:
    source: 'fitted: GRID s1 fitting set'
    tokens: 106
    residual_mm: 0.564
    token_spread_mm: 1.0075
    class: PP
    u:
      zygomaticus_major: 0.0723
      levator_anguli_oris: 0.0726
      buccinator: 0.0285
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1031
      orbicularis_marginalis: 0.3981
      jaw_mm: 5.3006
  R:
    source: 'fitted: GRID s1 fitting set'
    tokens: 168
    residual_mm: 0.7668
    token_spread_mm: 1.3573
    class: RR
    u:
      levator_labii_superioris: 0.0056
      risorius: 0.0044
      buccinator: 0.0032
      depressor_anguli_oris: 0.1192
      depressor_labii_inferioris: 0.6235
      orbicularis_oris: 0.2457
      orbicularis_marginalis: 0.2325
      jaw_mm: 2.3155
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 1.6104
    token_spread_mm: 1.4835
    class: SS
    u:
      levator_labii_superioris: 1.0
      zygomaticus_major: 0.2253
      risorius: 0.0082
      buccinator: 0.0108
      depressor_anguli_oris: 0.0063
      depressor_labii_inferioris: 0.3658
      mentalis: 0.2296
      orbicularis_oris: 0.1274
      jaw_mm: 0.8576
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.94
      zygomaticus_major: 0.0049
      levator_anguli_oris: 0.0118
      risorius: 0.2617
      buccinator: 0.0045
      depressor_labii_inferioris: 0.7578
      mentalis: 0.0124
      orbicularis_oris: 0.0034
      orbicularis_marginalis: 0.0042
      jaw_mm: 6.4276
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 1.635
    token_spread_mm: 1.8607
    class: DD
    u:
      levator_labii_superioris: 0.791
      zygomaticus_major: 0.0185
      levator_anguli_oris: 0.0145
      risorius: 0.4473
      buccinator: 0.0299
      depressor_labii_inferioris: 0.8422
      jaw_mm: 8.8846
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 1.8825
    token_spread_mm: 0.7457
    class: TH
    u:
      levator_labii_superioris: 0.7899
      zygomaticus_major: 0.5976
      levator_anguli_oris: 0.0055
      risorius: 0.0007
      buccinator: 0.0035
      mentalis: 0.564
      orbicularis_marginalis: 0.0607
  UH:
    source: class ou from UW
    class: ou
    u:
      levator_labii_superioris: 0.1841
      zygomaticus_major: 0.0097
      levator_anguli_oris: 0.0073
      risorius: 0.0132
      buccinator: 0.0248
      depressor_anguli_oris: 0.0188
      depressor_labii_inferioris: 0.7494
      orbicularis_oris: 0.2159
      jaw_mm: 3.0202
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.9795
    token_spread_mm: 1.3574
    class: ou
    u:
      levator_labii_superioris: 0.1841
      zygomaticus_major: 0.0097
      levator_anguli_oris: 0.0073
      risorius: 0.0132
      buccinator: 0.0248
      depressor_anguli_oris: 0.0188
      depressor_labii_inferioris: 0.7494
      orbicularis_oris: 0.2159
      jaw_mm: 3.0202
  V:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4693
    token_spread_mm: 0.9711
    class: FF
    u:
      levator_labii_superioris: 0.8971
      zygomaticus_major: 0.1239
      levator_anguli_oris: 0.0569
      risorius: 0.0466
      orbicularis_oris: 0.1542
      orbicularis_marginalis: 0.1361
      jaw_mm: 3.1621
  W:
    source: 'fitted: GRID s1 fitting set'
    tokens: 124
    residual_mm: 0.9626
    token_spread_mm: 1.2243
    class: ou
    u:
      zygomaticus_major: 0.0043
      levator_anguli_oris: 0.0306
      depressor_labii_inferioris: 0.6093
      mentalis: 0.3295
      orbicularis_oris: 0.1994
      orbicularis_marginalis: 0.1489
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.6717
    token_spread_mm: 0.8781
    class: ih
    u:
      levator_labii_superioris: 0.3581
      zygomaticus_major: 0.001
      risorius: 0.0646
      buccinator: 0.002
      depressor_anguli_oris: 0.5447
      depressor_labii_inferioris: 0.7273
      jaw_mm: 4.4977
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.4241
    token_spread_mm: 1.2843
    class: SS
    u:
      levator_labii_superioris: 0.8054
      zygomaticus_major: 0.0124
      levator_anguli_oris: 0.0103
      risorius: 0.009
      buccinator: 0.0093
      depressor_labii_inferioris: 0.0292
      orbicularis_marginalis: 0.0723
      jaw_mm: 1.8877
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.94
      zygomaticus_major: 0.0049
      levator_anguli_oris: 0.0118
      risorius: 0.2617
      buccinator: 0.0045
      depressor_labii_inferioris: 0.7578
      mentalis: 0.0124
      orbicularis_oris: 0.0034
      orbicularis_marginalis: 0.0042
      jaw_mm: 6.4276
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

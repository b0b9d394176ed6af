# Viseme table fitted to GRID s1 lip tracks (issue 3); regenerate with the command in
# generated_by, never edit by hand.  Read through synth.visemes.load_visemes.
format: musclemouth-visemes
version: 2
generated_by: say-fit --build-visemes ../shared/data/grid_s1 --out visemes/ --workers 2
generated_on: '2026-12-17'
split:
  rule: ids sorted; index i (0-based) held out when i % 6 == 0, fitted otherwise
  n_fitting: 200
  n_heldout: 40
fit:
  target_frame: 'consonants: min inner aperture (the constriction); vowels: max summed distance of the seven points from the
    utterance''s rest'
  aggregate: the key motions from rest that best reproduce every valid frame of the fitting set through the dominance blend
    (least squares, ridge towards the target-frame medians); added to the fitting set's median rest and fitted once (synth.fit.fit_static)
  blend:
    theta_anticipatory_per_s: 6.5
    theta_carryover_per_s: 22.0
    exponent: 0.75
    lips_lead_s: 0.04
    jaw_lead_s: 0.04
    response_lag_s: 0.041
    ridge: 2.0
    fixed: P B M F V keep their target-frame medians (the constriction)
  residual_mm: mean point distance of the fitted posture from that target
  token_spread_mm: median over tokens of their mean point distance from the median target
  max_tokens_per_phoneme: null
visemes:
  AA:
    source: 'fitted: GRID s1 fitting set'
    tokens: 9
    residual_mm: 2.3879
    token_spread_mm: 0.8615
    class: aa
    u:
      levator_labii_superioris: 0.2512
      zygomaticus_major: 0.0463
      risorius: 0.1227
      depressor_anguli_oris: 0.0452
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.008
      jaw_mm: 11.104
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.5481
    token_spread_mm: 1.2321
    class: aa
    u:
      zygomaticus_major: 0.0016
      risorius: 0.1647
      depressor_anguli_oris: 0.105
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2423
      orbicularis_marginalis: 0.0529
      jaw_mm: 6.5776
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.6526
    token_spread_mm: 1.6651
    class: aa
    u:
      levator_labii_superioris: 0.7436
      zygomaticus_major: 0.1029
      levator_anguli_oris: 0.0303
      risorius: 0.0469
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.7173
      orbicularis_oris: 0.1795
      jaw_mm: 4.7641
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 1.414
    token_spread_mm: 1.1655
    class: oh
    u:
      levator_labii_superioris: 0.4576
      zygomaticus_major: 0.0004
      levator_anguli_oris: 0.0586
      depressor_labii_inferioris: 0.635
      orbicularis_oris: 0.253
      jaw_mm: 5.4095
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.4623
    token_spread_mm: 1.3119
    class: aa
    u:
      levator_labii_superioris: 0.6694
      zygomaticus_major: 0.1423
      levator_anguli_oris: 0.0002
      risorius: 0.1697
      depressor_labii_inferioris: 0.7996
      orbicularis_oris: 0.1093
      jaw_mm: 4.2082
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 0.889
    token_spread_mm: 1.4722
    class: aa
    u:
      levator_labii_superioris: 0.4762
      zygomaticus_major: 0.0357
      risorius: 0.1911
      depressor_anguli_oris: 0.1112
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0619
      jaw_mm: 10.4807
  B:
    source: 'fitted: GRID s1 fitting set'
    tokens: 151
    residual_mm: 0.6839
    token_spread_mm: 1.083
    class: PP
    u:
      zygomaticus_major: 0.07
      levator_anguli_oris: 0.2581
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.107
      orbicularis_marginalis: 0.4579
      jaw_mm: 6.3863
  CH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 6
    residual_mm: 1.4593
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.9223
      zygomaticus_major: 0.1002
      risorius: 0.116
      depressor_labii_inferioris: 0.8471
      orbicularis_oris: 0.0072
      jaw_mm: 5.5574
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.4937
    token_spread_mm: 1.4422
    class: DD
    u:
      levator_labii_superioris: 0.3181
      risorius: 0.24
      depressor_anguli_oris: 0.2551
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0934
      jaw_mm: 7.0114
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 1.5501
    token_spread_mm: 1.0832
    class: TH
    u:
      levator_labii_superioris: 0.7503
      depressor_anguli_oris: 0.0001
      mentalis: 0.7197
      orbicularis_oris: 0.242
      orbicularis_marginalis: 0.046
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.6206
    token_spread_mm: 1.5406
    class: E
    u:
      levator_labii_superioris: 0.6515
      zygomaticus_major: 0.0237
      risorius: 0.1814
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0717
      jaw_mm: 6.0042
  ER:
    source: class RR from R
    class: RR
    u:
      risorius: 0.0711
      depressor_anguli_oris: 0.0511
      depressor_labii_inferioris: 0.8333
      orbicularis_oris: 0.3073
      orbicularis_marginalis: 0.2039
      jaw_mm: 4.1986
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 1.4579
    token_spread_mm: 1.274
    class: E
    u:
      levator_labii_superioris: 0.6543
      zygomaticus_major: 0.2251
      risorius: 0.1515
      depressor_labii_inferioris: 0.9691
      jaw_mm: 9.2268
  F:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4899
    token_spread_mm: 1.2531
    class: FF
    u:
      levator_labii_superioris: 0.696
      zygomaticus_major: 0.1458
      levator_anguli_oris: 0.2114
      orbicularis_oris: 0.0526
      orbicularis_marginalis: 0.0912
      jaw_mm: 2.5587
  G:
    source: 'fitted: GRID s1 fitting set'
    tokens: 101
    residual_mm: 1.1308
    token_spread_mm: 1.5179
    class: kk
    u:
      levator_labii_superioris: 0.6366
      zygomaticus_major: 0.2944
      levator_anguli_oris: 0.0001
      risorius: 0.0689
      depressor_labii_inferioris: 1.0
      jaw_mm: 4.4997
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.7436
      zygomaticus_major: 0.1029
      levator_anguli_oris: 0.0303
      risorius: 0.0469
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.7173
      orbicularis_oris: 0.1795
      jaw_mm: 4.7641
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 0.6732
    token_spread_mm: 1.482
    class: ih
    u:
      levator_labii_superioris: 0.8112
      risorius: 0.174
      depressor_anguli_oris: 0.092
      depressor_labii_inferioris: 0.8905
      orbicularis_oris: 0.0162
      jaw_mm: 6.2441
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 0.8536
    token_spread_mm: 1.2846
    class: ih
    u:
      levator_labii_superioris: 0.7839
      zygomaticus_major: 0.063
      levator_anguli_oris: 0.0002
      risorius: 0.236
      buccinator: 0.0003
      depressor_labii_inferioris: 0.9097
      orbicularis_oris: 0.003
      jaw_mm: 5.6343
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.8801
    token_spread_mm: 1.1509
    class: CH
    u:
      levator_labii_superioris: 0.5579
      risorius: 0.0331
      depressor_anguli_oris: 0.2907
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0591
      jaw_mm: 4.3704
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 2.0858
    token_spread_mm: 1.2193
    class: kk
    u:
      levator_labii_superioris: 0.7078
      zygomaticus_major: 0.598
      depressor_labii_inferioris: 0.6941
      jaw_mm: 6.3156
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 1.1218
    token_spread_mm: 1.6319
    class: nn
    u:
      levator_labii_superioris: 0.2529
      mentalis: 0.8215
      orbicularis_oris: 0.4249
      orbicularis_marginalis: 0.0757
      jaw_mm: 1.837
  M:
    source: 'fitted: GRID s1 fitting set'
    tokens: 7
    residual_mm: 0.5579
    token_spread_mm: 0.908
    class: PP
    u:
      zygomaticus_major: 0.0244
      levator_anguli_oris: 0.0302
      risorius: 0.0003
      buccinator: 0.0267
      depressor_anguli_oris: 0.0002
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1369
      orbicularis_marginalis: 0.3521
      jaw_mm: 4.549
  N:
    source: 'fitted: GRID s1 fitting set'
    tokens: 394
    residual_mm: 0.2776
    token_spread_mm: 1.7909
    class: nn
    u:
      levator_labii_superioris: 0.1319
      zygomaticus_major: 0.1141
      levator_anguli_oris: 0.0007
      risorius: 0.1093
      depressor_labii_inferioris: 0.9506
      orbicularis_oris: 0.2116
      orbicularis_marginalis: 0.2703
      jaw_mm: 3.9425
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.7078
      zygomaticus_major: 0.598
      depressor_labii_inferioris: 0.6941
      jaw_mm: 6.3156
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.6407
    token_spread_mm: 1.1563
    class: oh
    u:
      levator_labii_superioris: 0.5196
      risorius: 0.045
      depressor_anguli_oris: 0.3327
      depressor_labii_inferioris: 0.3461
      orbicularis_oris: 0.0303
      jaw_mm: 5.1852
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.5196
      risorius: 0.045
      depressor_anguli_oris: 0.3327
      depressor_labii_inferioris: 0.3461
      orbicularis_oris: 0.0303
      jaw_mm: 5.1852
  P:
    source: 'fitted: GRID s1 fitting set'
    tokens: 106
    residual_mm: 0.5543
    token_spread_mm: 1.0762
    class: PP
    u:
      zygomaticus_major: 0.1146
      levator_anguli_oris: 0.0649
      risorius: 0.021
      buccinator: 0.0274
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1655
      orbicularis_marginalis: 0.441
      jaw_mm: 5.4054
  R:
    source: 'fitted: GRID s1 fitting set'
    tokens: 168
    residual_mm: 0.7107
    token_spread_mm: 1.3551
    class: RR
    u:
      risorius: 0.0711
      depressor_anguli_oris: 0.0511
      depressor_labii_inferioris: 0.8333
      orbicularis_oris: 0.3073
      orbicularis_marginalis: 0.2039
      jaw_mm: 4.1986
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 2.2003
    token_spread_mm: 1.5115
    class: SS
    u:
      levator_labii_superioris: 0.5402
      zygomaticus_major: 0.6269
      levator_anguli_oris: 0.1405
      mentalis: 0.6604
      orbicularis_marginalis: 0.032
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9223
      zygomaticus_major: 0.1002
      risorius: 0.116
      depressor_labii_inferioris: 0.8471
      orbicularis_oris: 0.0072
      jaw_mm: 5.5574
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 3.1628
    token_spread_mm: 1.8753
    class: DD
    u:
      levator_labii_superioris: 0.5637
      zygomaticus_major: 0.298
      risorius: 0.421
      depressor_labii_inferioris: 0.7174
      jaw_mm: 14.2518
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 1.1983
    token_spread_mm: 0.8833
    class: TH
    u:
      levator_labii_superioris: 1.0
      zygomaticus_major: 0.3336
      levator_anguli_oris: 0.0001
      mentalis: 0.3312
      orbicularis_oris: 0.1249
      orbicularis_marginalis: 0.0853
  UH:
    source: class ou from UW
    class: ou
    u:
      levator_labii_superioris: 0.198
      risorius: 0.0092
      depressor_anguli_oris: 0.0236
      depressor_labii_inferioris: 0.7855
      orbicularis_oris: 0.2027
      jaw_mm: 2.9319
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.9083
    token_spread_mm: 1.4041
    class: ou
    u:
      levator_labii_superioris: 0.198
      risorius: 0.0092
      depressor_anguli_oris: 0.0236
      depressor_labii_inferioris: 0.7855
      orbicularis_oris: 0.2027
      jaw_mm: 2.9319
  V:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4491
    token_spread_mm: 0.9632
    class: FF
    u:
      levator_labii_superioris: 0.9032
      zygomaticus_major: 0.117
      levator_anguli_oris: 0.0514
      risorius: 0.055
      orbicularis_oris: 0.1481
      orbicularis_marginalis: 0.1471
      jaw_mm: 3.3616
  W:
    source: 'fitted: GRID s1 fitting set'
    tokens: 124
    residual_mm: 1.1196
    token_spread_mm: 1.2575
    class: ou
    u:
      depressor_anguli_oris: 0.0126
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2946
      orbicularis_marginalis: 0.346
      jaw_mm: 4.6752
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.7905
    token_spread_mm: 0.9703
    class: ih
    u:
      levator_labii_superioris: 0.3424
      risorius: 0.1121
      depressor_anguli_oris: 0.4865
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0226
      jaw_mm: 5.0794
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.5726
    token_spread_mm: 1.3606
    class: SS
    u:
      levator_labii_superioris: 0.83
      risorius: 0.0279
      depressor_anguli_oris: 0.0408
      orbicularis_oris: 0.019
      jaw_mm: 2.1753
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9223
      zygomaticus_major: 0.1002
      risorius: 0.116
      depressor_labii_inferioris: 0.8471
      orbicularis_oris: 0.0072
      jaw_mm: 5.5574
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

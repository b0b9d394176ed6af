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
      levator_labii_superioris: 0.2513
      zygomaticus_major: 0.0465
      levator_anguli_oris: 0.0001
      risorius: 0.1226
      depressor_anguli_oris: 0.0453
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.008
      jaw_mm: 11.104
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.548
    token_spread_mm: 1.2321
    class: aa
    u:
      zygomaticus_major: 0.0007
      risorius: 0.1653
      depressor_anguli_oris: 0.1039
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2421
      orbicularis_marginalis: 0.053
      jaw_mm: 6.5778
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.6526
    token_spread_mm: 1.6651
    class: aa
    u:
      levator_labii_superioris: 0.7432
      zygomaticus_major: 0.1011
      levator_anguli_oris: 0.0328
      risorius: 0.0476
      depressor_labii_inferioris: 0.7178
      orbicularis_oris: 0.1788
      jaw_mm: 4.7634
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 1.4217
    token_spread_mm: 1.1655
    class: oh
    u:
      levator_labii_superioris: 0.4508
      zygomaticus_major: 0.0001
      levator_anguli_oris: 0.0571
      depressor_labii_inferioris: 0.6401
      orbicularis_oris: 0.2523
      jaw_mm: 5.4316
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.4622
    token_spread_mm: 1.3119
    class: aa
    u:
      levator_labii_superioris: 0.6711
      zygomaticus_major: 0.1418
      levator_anguli_oris: 0.0009
      risorius: 0.1694
      depressor_labii_inferioris: 0.7997
      orbicularis_oris: 0.1086
      jaw_mm: 4.2079
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 0.889
    token_spread_mm: 1.4722
    class: aa
    u:
      levator_labii_superioris: 0.4762
      zygomaticus_major: 0.0358
      risorius: 0.191
      depressor_anguli_oris: 0.1113
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0617
      jaw_mm: 10.4803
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
    residual_mm: 1.4596
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.9131
      zygomaticus_major: 0.1008
      risorius: 0.1164
      depressor_labii_inferioris: 0.8525
      orbicularis_oris: 0.0086
      jaw_mm: 5.5498
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.4937
    token_spread_mm: 1.4422
    class: DD
    u:
      levator_labii_superioris: 0.318
      risorius: 0.2401
      depressor_anguli_oris: 0.2549
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0935
      jaw_mm: 7.0114
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 1.5524
    token_spread_mm: 1.0832
    class: TH
    u:
      levator_labii_superioris: 0.7616
      mentalis: 0.7056
      orbicularis_oris: 0.2427
      orbicularis_marginalis: 0.0475
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.6207
    token_spread_mm: 1.5406
    class: E
    u:
      levator_labii_superioris: 0.6499
      zygomaticus_major: 0.0239
      risorius: 0.1816
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0722
      jaw_mm: 6.0048
  ER:
    source: class RR from R
    class: RR
    u:
      risorius: 0.0711
      depressor_anguli_oris: 0.0511
      depressor_labii_inferioris: 0.8332
      orbicularis_oris: 0.3073
      orbicularis_marginalis: 0.2039
      jaw_mm: 4.1986
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 1.4581
    token_spread_mm: 1.274
    class: E
    u:
      levator_labii_superioris: 0.6596
      zygomaticus_major: 0.2245
      risorius: 0.1526
      depressor_labii_inferioris: 0.9633
      jaw_mm: 9.2325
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
    residual_mm: 1.1307
    token_spread_mm: 1.5179
    class: kk
    u:
      levator_labii_superioris: 0.6372
      zygomaticus_major: 0.2951
      levator_anguli_oris: 0.0001
      risorius: 0.0675
      buccinator: 0.0001
      depressor_labii_inferioris: 1.0
      jaw_mm: 4.501
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.7432
      zygomaticus_major: 0.1011
      levator_anguli_oris: 0.0328
      risorius: 0.0476
      depressor_labii_inferioris: 0.7178
      orbicularis_oris: 0.1788
      jaw_mm: 4.7634
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 0.6721
    token_spread_mm: 1.482
    class: ih
    u:
      levator_labii_superioris: 0.8239
      zygomaticus_major: 0.0001
      risorius: 0.1693
      depressor_anguli_oris: 0.0938
      depressor_labii_inferioris: 0.8953
      orbicularis_oris: 0.0088
      jaw_mm: 6.2369
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 0.8525
    token_spread_mm: 1.2846
    class: ih
    u:
      levator_labii_superioris: 0.7887
      zygomaticus_major: 0.065
      risorius: 0.2307
      depressor_labii_inferioris: 0.9153
      orbicularis_oris: 0.0001
      jaw_mm: 5.6254
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.88
    token_spread_mm: 1.1509
    class: CH
    u:
      levator_labii_superioris: 0.5614
      risorius: 0.0337
      depressor_anguli_oris: 0.2897
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0576
      jaw_mm: 4.3706
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 2.0858
    token_spread_mm: 1.2193
    class: kk
    u:
      levator_labii_superioris: 0.7075
      zygomaticus_major: 0.5981
      levator_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.6943
      jaw_mm: 6.3149
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 1.1219
    token_spread_mm: 1.6319
    class: nn
    u:
      levator_labii_superioris: 0.2554
      mentalis: 0.8185
      orbicularis_oris: 0.4247
      orbicularis_marginalis: 0.0766
      jaw_mm: 1.8452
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
    residual_mm: 0.2775
    token_spread_mm: 1.7909
    class: nn
    u:
      levator_labii_superioris: 0.1318
      zygomaticus_major: 0.1143
      levator_anguli_oris: 0.0001
      risorius: 0.1093
      depressor_labii_inferioris: 0.9501
      orbicularis_oris: 0.212
      orbicularis_marginalis: 0.2704
      jaw_mm: 3.9442
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.7075
      zygomaticus_major: 0.5981
      levator_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.6943
      jaw_mm: 6.3149
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.6407
    token_spread_mm: 1.1563
    class: oh
    u:
      levator_labii_superioris: 0.5196
      risorius: 0.045
      depressor_anguli_oris: 0.3325
      depressor_labii_inferioris: 0.3464
      orbicularis_oris: 0.0302
      jaw_mm: 5.1847
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.5196
      risorius: 0.045
      depressor_anguli_oris: 0.3325
      depressor_labii_inferioris: 0.3464
      orbicularis_oris: 0.0302
      jaw_mm: 5.1847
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
      depressor_labii_inferioris: 0.8332
      orbicularis_oris: 0.3073
      orbicularis_marginalis: 0.2039
      jaw_mm: 4.1986
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 2.2002
    token_spread_mm: 1.5115
    class: SS
    u:
      levator_labii_superioris: 0.5446
      zygomaticus_major: 0.627
      levator_anguli_oris: 0.1373
      mentalis: 0.6586
      orbicularis_marginalis: 0.0325
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9131
      zygomaticus_major: 0.1008
      risorius: 0.1164
      depressor_labii_inferioris: 0.8525
      orbicularis_oris: 0.0086
      jaw_mm: 5.5498
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 3.1628
    token_spread_mm: 1.8753
    class: DD
    u:
      levator_labii_superioris: 0.5645
      zygomaticus_major: 0.2979
      risorius: 0.421
      depressor_labii_inferioris: 0.7165
      jaw_mm: 14.2537
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 1.1987
    token_spread_mm: 0.8833
    class: TH
    u:
      levator_labii_superioris: 0.9996
      zygomaticus_major: 0.333
      levator_anguli_oris: 0.0005
      mentalis: 0.3333
      orbicularis_oris: 0.1242
      orbicularis_marginalis: 0.0852
  UH:
    source: class ou from UW
    class: ou
    u:
      levator_labii_superioris: 0.1979
      levator_anguli_oris: 0.0001
      risorius: 0.0094
      depressor_anguli_oris: 0.0236
      depressor_labii_inferioris: 0.7856
      orbicularis_oris: 0.2029
      jaw_mm: 2.932
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.9083
    token_spread_mm: 1.4041
    class: ou
    u:
      levator_labii_superioris: 0.1979
      levator_anguli_oris: 0.0001
      risorius: 0.0094
      depressor_anguli_oris: 0.0236
      depressor_labii_inferioris: 0.7856
      orbicularis_oris: 0.2029
      jaw_mm: 2.932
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
      orbicularis_oris: 0.2948
      orbicularis_marginalis: 0.3459
      jaw_mm: 4.6751
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.7906
    token_spread_mm: 0.9703
    class: ih
    u:
      levator_labii_superioris: 0.3424
      risorius: 0.1121
      depressor_anguli_oris: 0.4864
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0224
      jaw_mm: 5.079
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.5726
    token_spread_mm: 1.3606
    class: SS
    u:
      levator_labii_superioris: 0.8302
      risorius: 0.0278
      depressor_anguli_oris: 0.0409
      orbicularis_oris: 0.019
      jaw_mm: 2.1753
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9131
      zygomaticus_major: 0.1008
      risorius: 0.1164
      depressor_labii_inferioris: 0.8525
      orbicularis_oris: 0.0086
      jaw_mm: 5.5498
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

# Viseme table fitted to GRID s1 lip tracks (issue 3); regenerate with the command in
# generated_by, never edit by hand.  Read through synth.visemes.load_visemes.
format: musclemouth-visemes
version: 2
generated_by: say-fit --build-visemes ../shared/data/grid_s1 --out visemes/ --workers 2 -q
generated_on: '2026-12-17'
split:
  rule: ids sorted; index i (0-based) held out when i % 6 == 0, fitted otherwise
  n_fitting: 200
  n_heldout: 40
alignments: data/grid_s1/phones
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
    residual_mm: 2.5543
    token_spread_mm: 0.863
    class: aa
    u:
      levator_labii_superioris: 0.3447
      zygomaticus_major: 0.0321
      risorius: 0.1464
      depressor_anguli_oris: 0.0828
      depressor_labii_inferioris: 1.0
      jaw_mm: 12.3446
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.5332
    token_spread_mm: 1.2001
    class: aa
    u:
      risorius: 0.1704
      depressor_anguli_oris: 0.1225
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2334
      orbicularis_marginalis: 0.0254
      jaw_mm: 6.3856
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.6955
    token_spread_mm: 1.636
    class: aa
    u:
      levator_labii_superioris: 0.7749
      zygomaticus_major: 0.11
      levator_anguli_oris: 0.0518
      risorius: 0.0491
      depressor_anguli_oris: 0.0003
      depressor_labii_inferioris: 0.6294
      orbicularis_oris: 0.1922
      jaw_mm: 4.7535
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 1.5514
    token_spread_mm: 1.1143
    class: oh
    u:
      levator_labii_superioris: 0.4597
      zygomaticus_major: 0.0029
      levator_anguli_oris: 0.0572
      depressor_labii_inferioris: 0.5991
      orbicularis_oris: 0.2439
      jaw_mm: 6.0898
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.4823
    token_spread_mm: 1.4049
    class: aa
    u:
      levator_labii_superioris: 0.7151
      zygomaticus_major: 0.1533
      risorius: 0.1634
      depressor_labii_inferioris: 0.7919
      orbicularis_oris: 0.0881
      jaw_mm: 4.7393
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 0.8611
    token_spread_mm: 1.411
    class: aa
    u:
      levator_labii_superioris: 0.4602
      zygomaticus_major: 0.0305
      risorius: 0.1921
      depressor_anguli_oris: 0.108
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.051
      jaw_mm: 10.9845
  B:
    source: 'fitted: GRID s1 fitting set'
    tokens: 151
    residual_mm: 0.6908
    token_spread_mm: 1.0979
    class: PP
    u:
      zygomaticus_major: 0.084
      levator_anguli_oris: 0.2245
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1062
      orbicularis_marginalis: 0.4791
      jaw_mm: 6.7883
  CH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 6
    residual_mm: 1.3473
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.9312
      zygomaticus_major: 0.0633
      risorius: 0.1631
      depressor_labii_inferioris: 0.837
      orbicularis_oris: 0.0027
      jaw_mm: 5.9654
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.4141
    token_spread_mm: 1.5062
    class: DD
    u:
      levator_labii_superioris: 0.1647
      risorius: 0.2576
      depressor_anguli_oris: 0.2984
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1396
      jaw_mm: 6.1839
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 1.2881
    token_spread_mm: 1.0717
    class: TH
    u:
      levator_labii_superioris: 0.7212
      depressor_anguli_oris: 0.0419
      mentalis: 0.7205
      orbicularis_oris: 0.2364
      orbicularis_marginalis: 0.0436
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.7005
    token_spread_mm: 1.4887
    class: E
    u:
      levator_labii_superioris: 0.6913
      zygomaticus_major: 0.0338
      levator_anguli_oris: 0.0001
      risorius: 0.1758
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0495
      jaw_mm: 6.8631
  ER:
    source: class RR from R
    class: RR
    u:
      risorius: 0.0293
      buccinator: 0.0001
      depressor_anguli_oris: 0.0695
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.3016
      orbicularis_marginalis: 0.298
      jaw_mm: 3.6342
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 1.7755
    token_spread_mm: 1.2748
    class: E
    u:
      levator_labii_superioris: 0.6333
      zygomaticus_major: 0.3397
      risorius: 0.145
      depressor_labii_inferioris: 0.882
      jaw_mm: 10.6215
  F:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4811
    token_spread_mm: 1.2782
    class: FF
    u:
      levator_labii_superioris: 0.7114
      zygomaticus_major: 0.1477
      levator_anguli_oris: 0.2095
      orbicularis_oris: 0.053
      orbicularis_marginalis: 0.0972
      jaw_mm: 2.6135
  G:
    source: 'fitted: GRID s1 fitting set'
    tokens: 101
    residual_mm: 0.6576
    token_spread_mm: 1.532
    class: kk
    u:
      levator_labii_superioris: 0.5885
      zygomaticus_major: 0.1133
      levator_anguli_oris: 0.0389
      risorius: 0.1005
      buccinator: 0.0091
      depressor_labii_inferioris: 0.8332
      jaw_mm: 2.9967
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.7749
      zygomaticus_major: 0.11
      levator_anguli_oris: 0.0518
      risorius: 0.0491
      depressor_anguli_oris: 0.0003
      depressor_labii_inferioris: 0.6294
      orbicularis_oris: 0.1922
      jaw_mm: 4.7535
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 0.6853
    token_spread_mm: 1.5851
    class: ih
    u:
      levator_labii_superioris: 0.8231
      risorius: 0.1756
      depressor_anguli_oris: 0.0765
      depressor_labii_inferioris: 0.8875
      orbicularis_oris: 0.0187
      jaw_mm: 6.2082
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 0.8984
    token_spread_mm: 1.231
    class: ih
    u:
      levator_labii_superioris: 0.7761
      zygomaticus_major: 0.083
      risorius: 0.2414
      depressor_labii_inferioris: 0.8995
      jaw_mm: 5.9693
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.9942
    token_spread_mm: 1.2207
    class: CH
    u:
      levator_labii_superioris: 0.5645
      risorius: 0.0212
      depressor_anguli_oris: 0.3091
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0526
      jaw_mm: 4.4709
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 1.8096
    token_spread_mm: 1.113
    class: kk
    u:
      levator_labii_superioris: 0.7144
      zygomaticus_major: 0.5584
      levator_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.7272
      jaw_mm: 6.947
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 1.3868
    token_spread_mm: 1.5498
    class: nn
    u:
      levator_labii_superioris: 0.1527
      mentalis: 0.8196
      orbicularis_oris: 0.5138
      orbicularis_marginalis: 0.0001
      jaw_mm: 0.7206
  M:
    source: 'fitted: GRID s1 fitting set'
    tokens: 7
    residual_mm: 0.5949
    token_spread_mm: 0.8597
    class: PP
    u:
      zygomaticus_major: 0.0309
      levator_anguli_oris: 0.1231
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1539
      orbicularis_marginalis: 0.351
      jaw_mm: 4.5213
  N:
    source: 'fitted: GRID s1 fitting set'
    tokens: 394
    residual_mm: 0.3243
    token_spread_mm: 1.7385
    class: nn
    u:
      levator_labii_superioris: 0.1473
      zygomaticus_major: 0.1017
      risorius: 0.1847
      buccinator: 0.0002
      depressor_anguli_oris: 0.0034
      depressor_labii_inferioris: 0.833
      orbicularis_oris: 0.2723
      orbicularis_marginalis: 0.185
      jaw_mm: 3.9725
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.7144
      zygomaticus_major: 0.5584
      levator_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.7272
      jaw_mm: 6.947
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.6351
    token_spread_mm: 1.0799
    class: oh
    u:
      levator_labii_superioris: 0.5407
      risorius: 0.0707
      depressor_anguli_oris: 0.3193
      depressor_labii_inferioris: 0.4045
      orbicularis_oris: 0.0721
      jaw_mm: 4.9024
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.5407
      risorius: 0.0707
      depressor_anguli_oris: 0.3193
      depressor_labii_inferioris: 0.4045
      orbicularis_oris: 0.0721
      jaw_mm: 4.9024
  P:
    source: 'fitted: GRID s1 fitting set'
    tokens: 106
    residual_mm: 0.5049
    token_spread_mm: 1.0281
    class: PP
    u:
      zygomaticus_major: 0.123
      levator_anguli_oris: 0.0516
      risorius: 0.0307
      buccinator: 0.0307
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1839
      orbicularis_marginalis: 0.3962
      jaw_mm: 5.2865
  R:
    source: 'fitted: GRID s1 fitting set'
    tokens: 168
    residual_mm: 0.7955
    token_spread_mm: 1.3434
    class: RR
    u:
      risorius: 0.0293
      buccinator: 0.0001
      depressor_anguli_oris: 0.0695
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.3016
      orbicularis_marginalis: 0.298
      jaw_mm: 3.6342
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 2.6606
    token_spread_mm: 1.4689
    class: SS
    u:
      levator_labii_superioris: 0.5331
      zygomaticus_major: 0.7186
      levator_anguli_oris: 0.0896
      mentalis: 0.6259
      orbicularis_marginalis: 0.0327
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9312
      zygomaticus_major: 0.0633
      risorius: 0.1631
      depressor_labii_inferioris: 0.837
      orbicularis_oris: 0.0027
      jaw_mm: 5.9654
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 2.2596
    token_spread_mm: 1.826
    class: DD
    u:
      levator_labii_superioris: 0.6716
      zygomaticus_major: 0.183
      risorius: 0.3594
      depressor_labii_inferioris: 0.7861
      jaw_mm: 11.7708
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 1.0196
    token_spread_mm: 0.743
    class: TH
    u:
      levator_labii_superioris: 1.0
      zygomaticus_major: 0.3303
      mentalis: 0.3589
      orbicularis_oris: 0.1134
      orbicularis_marginalis: 0.084
  UH:
    source: class ou from UW
    class: ou
    u:
      levator_labii_superioris: 0.1244
      depressor_anguli_oris: 0.0129
      depressor_labii_inferioris: 0.7177
      orbicularis_oris: 0.213
      jaw_mm: 2.8932
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.9442
    token_spread_mm: 1.3984
    class: ou
    u:
      levator_labii_superioris: 0.1244
      depressor_anguli_oris: 0.0129
      depressor_labii_inferioris: 0.7177
      orbicularis_oris: 0.213
      jaw_mm: 2.8932
  V:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4581
    token_spread_mm: 1.0003
    class: FF
    u:
      levator_labii_superioris: 0.8933
      zygomaticus_major: 0.1036
      levator_anguli_oris: 0.0452
      risorius: 0.0507
      orbicularis_oris: 0.1326
      orbicularis_marginalis: 0.1474
      jaw_mm: 3.36
  W:
    source: 'fitted: GRID s1 fitting set'
    tokens: 124
    residual_mm: 1.1175
    token_spread_mm: 1.2388
    class: ou
    u:
      depressor_anguli_oris: 0.0353
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2515
      orbicularis_marginalis: 0.2639
      jaw_mm: 3.1618
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.7248
    token_spread_mm: 1.0818
    class: ih
    u:
      levator_labii_superioris: 0.3931
      risorius: 0.0989
      depressor_anguli_oris: 0.4756
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0162
      jaw_mm: 5.0186
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.6303
    token_spread_mm: 1.3427
    class: SS
    u:
      levator_labii_superioris: 0.7818
      zygomaticus_major: 0.0124
      risorius: 0.129
      depressor_anguli_oris: 0.06
      depressor_labii_inferioris: 0.2836
      orbicularis_oris: 0.1616
      jaw_mm: 2.2745
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9312
      zygomaticus_major: 0.0633
      risorius: 0.1631
      depressor_labii_inferioris: 0.837
      orbicularis_oris: 0.0027
      jaw_mm: 5.9654
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

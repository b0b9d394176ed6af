# Viseme table fitted to GRID s1 lip tracks (issue 3); regenerate with the command in
# generated_by, never edit by hand.  Read through synth.visemes.load_visemes.
format: musclemouth-visemes
version: 2
generated_by: say-fit --build-visemes ../shared/data/grid_s1 --out visemes/grid_s1_fitted.yaml --workers 2 --quiet
generated_on: '2026-12-14'
split:
  rule: ids sorted; index i (0-based) held out when i % 6 == 0, fitted otherwise
  n_fitting: 200
  n_heldout: 40
fit:
  target_frame: 'consonants: min inner aperture (the constriction); vowels: max summed distance of the seven points from the
    utterance''s rest'
  aggregate: per-point median over tokens of the motion from each utterance's rest, added to the fitting set's median rest
    and fitted once (synth.fit.fit_static)
  residual_mm: mean point distance of the fitted posture from that median target
  token_spread_mm: median over tokens of their mean point distance from the median target
  max_tokens_per_phoneme: null
visemes:
  AA:
    source: 'fitted: GRID s1 fitting set'
    tokens: 9
    residual_mm: 0.8459
    token_spread_mm: 0.8615
    class: aa
    u:
      levator_labii_superioris: 0.0848
      zygomaticus_major: 0.0037
      risorius: 0.1279
      depressor_anguli_oris: 0.0802
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1275
      jaw_mm: 7.3204
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.482
    token_spread_mm: 1.2321
    class: aa
    u:
      levator_labii_superioris: 0.4767
      zygomaticus_major: 0.0133
      risorius: 0.1748
      depressor_anguli_oris: 0.0991
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0714
      jaw_mm: 5.7087
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.4705
    token_spread_mm: 1.6651
    class: aa
    u:
      levator_labii_superioris: 0.5818
      zygomaticus_major: 0.0518
      levator_anguli_oris: 0.0334
      risorius: 0.0249
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.3915
      orbicularis_oris: 0.0103
      jaw_mm: 4.0059
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 1.2027
    token_spread_mm: 1.1655
    class: oh
    u:
      depressor_anguli_oris: 0.038
      depressor_labii_inferioris: 0.6803
      orbicularis_oris: 0.2526
      orbicularis_marginalis: 0.1483
      jaw_mm: 5.2043
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.57
    token_spread_mm: 1.3119
    class: aa
    u:
      levator_labii_superioris: 0.8013
      zygomaticus_major: 0.221
      risorius: 0.136
      depressor_labii_inferioris: 0.8209
      orbicularis_oris: 0.0104
      jaw_mm: 7.1552
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 0.5522
    token_spread_mm: 1.4722
    class: aa
    u:
      levator_labii_superioris: 0.1309
      zygomaticus_major: 0.0436
      risorius: 0.1699
      depressor_anguli_oris: 0.079
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.085
      jaw_mm: 8.3205
  B:
    source: 'fitted: GRID s1 fitting set'
    tokens: 151
    residual_mm: 0.6262
    token_spread_mm: 1.083
    class: PP
    u:
      zygomaticus_major: 0.0019
      levator_anguli_oris: 0.1857
      depressor_labii_inferioris: 0.9929
      orbicularis_oris: 0.061
      orbicularis_marginalis: 0.6977
      jaw_mm: 3.7522
  CH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 6
    residual_mm: 0.8627
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.8436
      zygomaticus_major: 0.1306
      levator_anguli_oris: 0.0611
      risorius: 0.0454
      depressor_labii_inferioris: 0.0969
      orbicularis_oris: 0.2552
      jaw_mm: 2.2256
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.3658
    token_spread_mm: 1.4422
    class: DD
    u:
      levator_labii_superioris: 0.4523
      zygomaticus_major: 0.0289
      risorius: 0.1459
      depressor_anguli_oris: 0.0651
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0812
      jaw_mm: 4.3754
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 0.3998
    token_spread_mm: 1.0832
    class: TH
    u:
      levator_labii_superioris: 0.6059
      risorius: 0.0576
      depressor_anguli_oris: 0.0127
      depressor_labii_inferioris: 0.2972
      orbicularis_oris: 0.2579
      orbicularis_marginalis: 0.5108
      jaw_mm: 3.2214
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.5589
    token_spread_mm: 1.5406
    class: E
    u:
      levator_labii_superioris: 0.57
      zygomaticus_major: 0.0325
      risorius: 0.2221
      buccinator: 0.0004
      depressor_anguli_oris: 0.036
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0694
      jaw_mm: 6.9258
  ER:
    source: class RR from R
    class: RR
    u:
      levator_labii_superioris: 0.0401
      risorius: 0.0825
      depressor_anguli_oris: 0.0575
      depressor_labii_inferioris: 0.6333
      orbicularis_oris: 0.2811
      orbicularis_marginalis: 0.5203
      jaw_mm: 3.8606
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 0.8648
    token_spread_mm: 1.274
    class: E
    u:
      levator_labii_superioris: 0.6793
      zygomaticus_major: 0.1986
      risorius: 0.2049
      depressor_labii_inferioris: 0.9172
      jaw_mm: 8.2859
  F:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4907
    token_spread_mm: 1.2531
    class: FF
    u:
      levator_labii_superioris: 0.684
      zygomaticus_major: 0.1522
      levator_anguli_oris: 0.2065
      orbicularis_oris: 0.058
      orbicularis_marginalis: 0.2632
      jaw_mm: 2.5445
  G:
    source: 'fitted: GRID s1 fitting set'
    tokens: 101
    residual_mm: 0.4232
    token_spread_mm: 1.5179
    class: kk
    u:
      levator_labii_superioris: 0.3384
      depressor_anguli_oris: 0.0711
      depressor_labii_inferioris: 0.0732
      jaw_mm: 3.4725
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.5818
      zygomaticus_major: 0.0518
      levator_anguli_oris: 0.0334
      risorius: 0.0249
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.3915
      orbicularis_oris: 0.0103
      jaw_mm: 4.0059
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 0.3562
    token_spread_mm: 1.482
    class: ih
    u:
      levator_labii_superioris: 0.5893
      risorius: 0.1947
      depressor_anguli_oris: 0.0736
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0712
      jaw_mm: 5.0323
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 0.5561
    token_spread_mm: 1.2846
    class: ih
    u:
      levator_labii_superioris: 0.7499
      risorius: 0.2346
      depressor_anguli_oris: 0.0095
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0029
      jaw_mm: 5.476
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.7779
    token_spread_mm: 1.1509
    class: CH
    u:
      levator_labii_superioris: 0.6611
      risorius: 0.1136
      depressor_anguli_oris: 0.0539
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0857
      jaw_mm: 5.1993
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 0.5418
    token_spread_mm: 1.2193
    class: kk
    u:
      levator_labii_superioris: 0.7962
      zygomaticus_major: 0.0593
      risorius: 0.1284
      depressor_labii_inferioris: 0.9962
      orbicularis_oris: 0.0099
      jaw_mm: 4.5369
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 0.3449
    token_spread_mm: 1.6319
    class: nn
    u:
      zygomaticus_major: 0.0906
      levator_anguli_oris: 0.0085
      risorius: 0.1672
      depressor_anguli_oris: 0.0262
      depressor_labii_inferioris: 0.7032
      orbicularis_oris: 0.2597
      orbicularis_marginalis: 0.0713
      jaw_mm: 3.9435
  M:
    source: 'fitted: GRID s1 fitting set'
    tokens: 7
    residual_mm: 0.5666
    token_spread_mm: 0.908
    class: PP
    u:
      zygomaticus_major: 0.0048
      levator_anguli_oris: 0.0299
      depressor_labii_inferioris: 0.8382
      orbicularis_oris: 0.106
      orbicularis_marginalis: 0.9149
      jaw_mm: 4.2764
  N:
    source: 'fitted: GRID s1 fitting set'
    tokens: 394
    residual_mm: 0.3659
    token_spread_mm: 1.7909
    class: nn
    u:
      levator_labii_superioris: 0.3139
      risorius: 0.0495
      depressor_anguli_oris: 0.0456
      depressor_labii_inferioris: 0.2534
      orbicularis_marginalis: 0.1017
      jaw_mm: 3.8516
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.7962
      zygomaticus_major: 0.0593
      risorius: 0.1284
      depressor_labii_inferioris: 0.9962
      orbicularis_oris: 0.0099
      jaw_mm: 4.5369
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.404
    token_spread_mm: 1.1563
    class: oh
    u:
      levator_labii_superioris: 0.1663
      depressor_anguli_oris: 0.2954
      depressor_labii_inferioris: 0.0002
      orbicularis_oris: 0.0447
      orbicularis_marginalis: 0.0357
      jaw_mm: 5.1702
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.1663
      depressor_anguli_oris: 0.2954
      depressor_labii_inferioris: 0.0002
      orbicularis_oris: 0.0447
      orbicularis_marginalis: 0.0357
      jaw_mm: 5.1702
  P:
    source: 'fitted: GRID s1 fitting set'
    tokens: 106
    residual_mm: 0.5106
    token_spread_mm: 1.0762
    class: PP
    u:
      zygomaticus_major: 0.0616
      levator_anguli_oris: 0.0004
      risorius: 0.0157
      buccinator: 0.0003
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1253
      orbicularis_marginalis: 0.6713
      jaw_mm: 3.2561
  R:
    source: 'fitted: GRID s1 fitting set'
    tokens: 168
    residual_mm: 0.551
    token_spread_mm: 1.3551
    class: RR
    u:
      levator_labii_superioris: 0.0401
      risorius: 0.0825
      depressor_anguli_oris: 0.0575
      depressor_labii_inferioris: 0.6333
      orbicularis_oris: 0.2811
      orbicularis_marginalis: 0.5203
      jaw_mm: 3.8606
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 0.4437
    token_spread_mm: 1.5115
    class: SS
    u:
      levator_labii_superioris: 0.6378
      zygomaticus_major: 0.0436
      levator_anguli_oris: 0.0077
      risorius: 0.0626
      depressor_anguli_oris: 0.0024
      depressor_labii_inferioris: 0.371
      orbicularis_oris: 0.0363
      jaw_mm: 2.8698
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.8436
      zygomaticus_major: 0.1306
      levator_anguli_oris: 0.0611
      risorius: 0.0454
      depressor_labii_inferioris: 0.0969
      orbicularis_oris: 0.2552
      jaw_mm: 2.2256
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 0.3212
    token_spread_mm: 1.8753
    class: DD
    u:
      levator_labii_superioris: 0.473
      risorius: 0.0796
      depressor_anguli_oris: 0.053
      depressor_labii_inferioris: 0.6241
      jaw_mm: 4.6562
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 0.4185
    token_spread_mm: 0.8833
    class: TH
    u:
      levator_labii_superioris: 0.8048
      zygomaticus_major: 0.1166
      risorius: 0.1159
      depressor_labii_inferioris: 0.1136
      orbicularis_oris: 0.2567
      orbicularis_marginalis: 0.3356
      jaw_mm: 1.0088
  UH:
    source: class ou from UW
    class: ou
    u:
      risorius: 0.0295
      depressor_anguli_oris: 0.072
      depressor_labii_inferioris: 0.8642
      orbicularis_oris: 0.2769
      orbicularis_marginalis: 0.1954
      jaw_mm: 3.9482
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.9527
    token_spread_mm: 1.4041
    class: ou
    u:
      risorius: 0.0295
      depressor_anguli_oris: 0.072
      depressor_labii_inferioris: 0.8642
      orbicularis_oris: 0.2769
      orbicularis_marginalis: 0.1954
      jaw_mm: 3.9482
  V:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.451
    token_spread_mm: 0.9632
    class: FF
    u:
      levator_labii_superioris: 0.8806
      zygomaticus_major: 0.1222
      levator_anguli_oris: 0.0536
      risorius: 0.0582
      buccinator: 0.0043
      orbicularis_oris: 0.1584
      orbicularis_marginalis: 0.4184
      jaw_mm: 3.3451
  W:
    source: 'fitted: GRID s1 fitting set'
    tokens: 124
    residual_mm: 0.585
    token_spread_mm: 1.2575
    class: ou
    u:
      depressor_anguli_oris: 0.0677
      depressor_labii_inferioris: 0.859
      orbicularis_oris: 0.1285
      orbicularis_marginalis: 0.8162
      jaw_mm: 4.2638
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.4288
    token_spread_mm: 0.9703
    class: ih
    u:
      levator_labii_superioris: 0.3535
      risorius: 0.0292
      depressor_anguli_oris: 0.1565
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0067
      jaw_mm: 3.5949
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.315
    token_spread_mm: 1.3606
    class: SS
    u:
      levator_labii_superioris: 0.6914
      zygomaticus_major: 0.0073
      levator_anguli_oris: 0.0022
      risorius: 0.0685
      buccinator: 0.0001
      depressor_anguli_oris: 0.0296
      orbicularis_marginalis: 0.1674
      jaw_mm: 2.342
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.8436
      zygomaticus_major: 0.1306
      levator_anguli_oris: 0.0611
      risorius: 0.0454
      depressor_labii_inferioris: 0.0969
      orbicularis_oris: 0.2552
      jaw_mm: 2.2256
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

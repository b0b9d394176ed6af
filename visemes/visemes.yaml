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
boundary_shifts:
  method: 'per (left, right) viseme class: the mean over the fitting set''s boundaries of the lip-fitted boundary minus the
    acoustic one, over tokens + 2 (synth.experiment.fit_boundary_shifts; applied by synth.articulation)'
  pairs:
    CH E:
      shift_s: 0.0419
      tokens: 9
    CH FF:
      shift_s: 0.0
      tokens: 2
    CH SS:
      shift_s: 0.0011
      tokens: 1
    CH TH:
      shift_s: 0.0
      tokens: 1
    CH ih:
      shift_s: 0.0415
      tokens: 6
    CH ou:
      shift_s: -0.02
      tokens: 2
    DD CH:
      shift_s: 0.0468
      tokens: 3
    DD DD:
      shift_s: 0.0141
      tokens: 5
    DD E:
      shift_s: 0.0164
      tokens: 18
    DD FF:
      shift_s: 0.0075
      tokens: 2
    DD PP:
      shift_s: 0.0379
      tokens: 45
    DD RR:
      shift_s: 0.0031
      tokens: 12
    DD SS:
      shift_s: -0.0141
      tokens: 6
    DD aa:
      shift_s: 0.0572
      tokens: 31
    DD ih:
      shift_s: 0.035
      tokens: 47
    DD kk:
      shift_s: 0.0472
      tokens: 19
    DD nn:
      shift_s: 0.0035
      tokens: 14
    DD oh:
      shift_s: 0.0075
      tokens: 2
    DD ou:
      shift_s: 0.0244
      tokens: 59
    DD sil:
      shift_s: 0.0078
      tokens: 1
    E CH:
      shift_s: -0.0006
      tokens: 6
    E DD:
      shift_s: 0.0409
      tokens: 125
    E E:
      shift_s: 0.0344
      tokens: 1
    E FF:
      shift_s: 0.0411
      tokens: 35
    E PP:
      shift_s: 0.0364
      tokens: 19
    E RR:
      shift_s: -0.0024
      tokens: 13
    E SS:
      shift_s: 0.0505
      tokens: 69
    E TH:
      shift_s: 0.0075
      tokens: 2
    E kk:
      shift_s: 0.0334
      tokens: 18
    E nn:
      shift_s: -0.0052
      tokens: 68
    E ou:
      shift_s: -0.0215
      tokens: 15
    FF DD:
      shift_s: 0.0344
      tokens: 1
    FF E:
      shift_s: 0.0178
      tokens: 1
    FF FF:
      shift_s: 0.0429
      tokens: 2
    FF SS:
      shift_s: 0.0582
      tokens: 13
    FF TH:
      shift_s: 0.0311
      tokens: 1
    FF aa:
      shift_s: 0.0298
      tokens: 54
    FF ih:
      shift_s: 0.0122
      tokens: 8
    FF oh:
      shift_s: 0.0428
      tokens: 22
    PP DD:
      shift_s: 0.0222
      tokens: 1
    PP FF:
      shift_s: -0.015
      tokens: 2
    PP SS:
      shift_s: 0.03
      tokens: 2
    PP aa:
      shift_s: 0.0166
      tokens: 47
    PP ih:
      shift_s: 0.006
      tokens: 66
    PP nn:
      shift_s: 0.0047
      tokens: 144
    PP ou:
      shift_s: -0.0063
      tokens: 2
    RR DD:
      shift_s: -0.0044
      tokens: 1
    RR E:
      shift_s: -0.006
      tokens: 49
    RR FF:
      shift_s: 0.0163
      tokens: 2
    RR PP:
      shift_s: 0.0217
      tokens: 10
    RR SS:
      shift_s: -0.0056
      tokens: 1
    RR ih:
      shift_s: 0.018
      tokens: 70
    RR nn:
      shift_s: -0.0294
      tokens: 15
    RR oh:
      shift_s: 0.0694
      tokens: 18
    RR ou:
      shift_s: 0.0388
      tokens: 2
    SS DD:
      shift_s: 0.0556
      tokens: 1
    SS E:
      shift_s: 0.0226
      tokens: 76
    SS FF:
      shift_s: 0.0489
      tokens: 3
    SS PP:
      shift_s: 0.0597
      tokens: 20
    SS RR:
      shift_s: -0.0003
      tokens: 13
    SS SS:
      shift_s: 0.014
      tokens: 3
    SS TH:
      shift_s: 0.0267
      tokens: 1
    SS ih:
      shift_s: 0.0017
      tokens: 58
    SS kk:
      shift_s: 0.0423
      tokens: 13
    SS nn:
      shift_s: 0.0004
      tokens: 16
    SS ou:
      shift_s: -0.0207
      tokens: 64
    SS sil:
      shift_s: 0.0755
      tokens: 46
    TH CH:
      shift_s: 0.0464
      tokens: 4
    TH DD:
      shift_s: 0.01
      tokens: 4
    TH E:
      shift_s: 0.0128
      tokens: 14
    TH FF:
      shift_s: 0.0067
      tokens: 1
    TH PP:
      shift_s: 0.049
      tokens: 5
    TH RR:
      shift_s: 0.0328
      tokens: 17
    TH SS:
      shift_s: -0.0016
      tokens: 3
    TH aa:
      shift_s: 0.0163
      tokens: 2
    TH ih:
      shift_s: 0.022
      tokens: 5
    TH kk:
      shift_s: 0.0328
      tokens: 4
    TH oh:
      shift_s: -0.0075
      tokens: 2
    TH ou:
      shift_s: 0.0238
      tokens: 2
    aa CH:
      shift_s: 0.0016
      tokens: 3
    aa DD:
      shift_s: 0.0233
      tokens: 108
    aa E:
      shift_s: 0.0693
      tokens: 17
    aa FF:
      shift_s: 0.0364
      tokens: 24
    aa PP:
      shift_s: 0.0184
      tokens: 6
    aa RR:
      shift_s: 0.0115
      tokens: 9
    aa SS:
      shift_s: -0.0026
      tokens: 10
    aa TH:
      shift_s: -0.0011
      tokens: 4
    aa aa:
      shift_s: 0.1175
      tokens: 6
    aa ih:
      shift_s: 0.0541
      tokens: 4
    aa kk:
      shift_s: 0.0267
      tokens: 50
    aa nn:
      shift_s: 0.0205
      tokens: 60
    aa ou:
      shift_s: 0.002
      tokens: 3
    aa sil:
      shift_s: -0.1313
      tokens: 57
    ih DD:
      shift_s: 0.002
      tokens: 8
    ih E:
      shift_s: 0.0453
      tokens: 9
    ih FF:
      shift_s: 0.0288
      tokens: 14
    ih RR:
      shift_s: 0.0222
      tokens: 18
    ih SS:
      shift_s: 0.0056
      tokens: 81
    ih TH:
      shift_s: 0.0099
      tokens: 53
    ih aa:
      shift_s: 0.0587
      tokens: 8
    ih kk:
      shift_s: 0.0549
      tokens: 22
    ih nn:
      shift_s: 0.0245
      tokens: 161
    ih ou:
      shift_s: 0.0149
      tokens: 21
    kk E:
      shift_s: 0.0239
      tokens: 56
    kk RR:
      shift_s: 0.0084
      tokens: 53
    kk SS:
      shift_s: 0.0141
      tokens: 28
    kk ih:
      shift_s: 0.0342
      tokens: 8
    nn CH:
      shift_s: 0.0202
      tokens: 5
    nn DD:
      shift_s: 0.0662
      tokens: 9
    nn E:
      shift_s: 0.0092
      tokens: 118
    nn FF:
      shift_s: 0.0098
      tokens: 8
    nn PP:
      shift_s: -0.0332
      tokens: 26
    nn RR:
      shift_s: -0.0383
      tokens: 11
    nn SS:
      shift_s: 0.0483
      tokens: 40
    nn aa:
      shift_s: -0.0124
      tokens: 124
    nn ih:
      shift_s: 0.0031
      tokens: 62
    nn kk:
      shift_s: 0.0312
      tokens: 19
    nn nn:
      shift_s: 0.019
      tokens: 1
    nn oh:
      shift_s: -0.01
      tokens: 2
    nn ou:
      shift_s: 0.0182
      tokens: 75
    nn sil:
      shift_s: 0.0677
      tokens: 97
    oh FF:
      shift_s: 0.0144
      tokens: 3
    oh PP:
      shift_s: 0.0252
      tokens: 9
    oh RR:
      shift_s: -0.0108
      tokens: 22
    oh SS:
      shift_s: -0.0212
      tokens: 3
    oh nn:
      shift_s: -0.019
      tokens: 9
    ou DD:
      shift_s: 0.0711
      tokens: 1
    ou E:
      shift_s: -0.0012
      tokens: 3
    ou FF:
      shift_s: 0.02
      tokens: 4
    ou PP:
      shift_s: 0.0468
      tokens: 24
    ou SS:
      shift_s: -0.0024
      tokens: 3
    ou TH:
      shift_s: 0.0033
      tokens: 1
    ou aa:
      shift_s: -0.0002
      tokens: 89
    ou ih:
      shift_s: 0.0254
      tokens: 61
    ou nn:
      shift_s: -0.0114
      tokens: 59
    ou ou:
      shift_s: 0.0232
      tokens: 9
    sil PP:
      shift_s: -0.1103
      tokens: 100
    sil SS:
      shift_s: -0.0005
      tokens: 51
    sil nn:
      shift_s: 0.0734
      tokens: 50
visemes:
  AA:
    source: 'fitted: GRID s1 fitting set'
    tokens: 9
    residual_mm: 2.6147
    token_spread_mm: 1.0005
    class: aa
    u:
      levator_labii_superioris: 0.4287
      zygomaticus_major: 0.0296
      risorius: 0.1624
      depressor_anguli_oris: 0.1037
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0026
      jaw_mm: 13.0641
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.5192
    token_spread_mm: 1.3554
    class: aa
    u:
      zygomaticus_major: 0.0167
      risorius: 0.1667
      depressor_anguli_oris: 0.0915
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.229
      orbicularis_marginalis: 0.0268
      jaw_mm: 6.6538
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.7043
    token_spread_mm: 1.5182
    class: aa
    u:
      levator_labii_superioris: 0.7806
      zygomaticus_major: 0.1156
      levator_anguli_oris: 0.0192
      risorius: 0.0457
      buccinator: 0.0001
      depressor_labii_inferioris: 0.7216
      orbicularis_oris: 0.1586
      jaw_mm: 4.9557
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 2.0986
    token_spread_mm: 1.3083
    class: oh
    u:
      levator_labii_superioris: 0.5291
      depressor_anguli_oris: 0.0558
      depressor_labii_inferioris: 0.9768
      orbicularis_oris: 0.2192
      jaw_mm: 6.69
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.5643
    token_spread_mm: 1.3836
    class: aa
    u:
      levator_labii_superioris: 0.8067
      zygomaticus_major: 0.1927
      levator_anguli_oris: 0.0001
      risorius: 0.1388
      depressor_labii_inferioris: 0.7915
      orbicularis_oris: 0.0352
      jaw_mm: 6.0405
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 0.9387
    token_spread_mm: 1.4364
    class: aa
    u:
      levator_labii_superioris: 0.6027
      zygomaticus_major: 0.0008
      risorius: 0.2369
      depressor_anguli_oris: 0.0794
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0401
      jaw_mm: 11.5356
  B:
    source: 'fitted: GRID s1 fitting set'
    tokens: 151
    residual_mm: 0.7187
    token_spread_mm: 1.1048
    class: PP
    u:
      zygomaticus_major: 0.0796
      levator_anguli_oris: 0.2088
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1188
      orbicularis_marginalis: 0.474
      jaw_mm: 6.685
  CH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 6
    residual_mm: 1.3512
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.9424
      zygomaticus_major: 0.0438
      risorius: 0.163
      depressor_labii_inferioris: 0.8355
      orbicularis_oris: 0.0077
      jaw_mm: 5.7923
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.4041
    token_spread_mm: 1.7818
    class: DD
    u:
      levator_labii_superioris: 0.0479
      risorius: 0.206
      depressor_anguli_oris: 0.2816
      depressor_labii_inferioris: 0.7713
      orbicularis_oris: 0.1401
      jaw_mm: 4.4143
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 1.2123
    token_spread_mm: 1.1061
    class: TH
    u:
      levator_labii_superioris: 0.7443
      mentalis: 0.7225
      orbicularis_oris: 0.244
      orbicularis_marginalis: 0.0453
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.7737
    token_spread_mm: 1.5617
    class: E
    u:
      levator_labii_superioris: 0.7408
      zygomaticus_major: 0.0551
      risorius: 0.1658
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0191
      jaw_mm: 7.6259
  ER:
    source: class RR from R
    class: RR
    u:
      risorius: 0.0374
      depressor_anguli_oris: 0.0704
      depressor_labii_inferioris: 0.9631
      orbicularis_oris: 0.3217
      orbicularis_marginalis: 0.2856
      jaw_mm: 3.3983
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 1.8829
    token_spread_mm: 1.2835
    class: E
    u:
      levator_labii_superioris: 0.61
      zygomaticus_major: 0.4035
      risorius: 0.1586
      depressor_labii_inferioris: 0.8279
      jaw_mm: 10.9715
  F:
    source: 'fitted: GRID s1 fitting set'
    tokens: 51
    residual_mm: 0.4634
    token_spread_mm: 1.3343
    class: FF
    u:
      levator_labii_superioris: 0.705
      zygomaticus_major: 0.144
      levator_anguli_oris: 0.213
      orbicularis_oris: 0.051
      orbicularis_marginalis: 0.0947
      jaw_mm: 2.5498
  G:
    source: 'fitted: GRID s1 fitting set'
    tokens: 101
    residual_mm: 0.331
    token_spread_mm: 1.6902
    class: kk
    u:
      levator_labii_superioris: 0.3842
      zygomaticus_major: 0.0244
      levator_anguli_oris: 0.176
      depressor_labii_inferioris: 0.1029
      mentalis: 0.0841
      jaw_mm: 2.1762
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.7806
      zygomaticus_major: 0.1156
      levator_anguli_oris: 0.0192
      risorius: 0.0457
      buccinator: 0.0001
      depressor_labii_inferioris: 0.7216
      orbicularis_oris: 0.1586
      jaw_mm: 4.9557
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 0.7762
    token_spread_mm: 1.5919
    class: ih
    u:
      levator_labii_superioris: 0.824
      risorius: 0.2058
      depressor_anguli_oris: 0.0484
      depressor_labii_inferioris: 0.8858
      orbicularis_oris: 0.018
      jaw_mm: 6.3279
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 0.9997
    token_spread_mm: 1.2173
    class: ih
    u:
      levator_labii_superioris: 0.7882
      zygomaticus_major: 0.0874
      risorius: 0.247
      depressor_labii_inferioris: 0.8774
      jaw_mm: 6.1953
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 1.0656
    token_spread_mm: 0.8796
    class: CH
    u:
      levator_labii_superioris: 0.6219
      risorius: 0.0124
      depressor_anguli_oris: 0.3199
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0229
      jaw_mm: 5.3252
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 1.6876
    token_spread_mm: 1.1561
    class: kk
    u:
      levator_labii_superioris: 0.8341
      zygomaticus_major: 0.3513
      risorius: 0.0416
      depressor_labii_inferioris: 0.773
      jaw_mm: 5.448
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 1.1265
    token_spread_mm: 1.5731
    class: nn
    u:
      levator_labii_superioris: 0.0162
      depressor_anguli_oris: 0.0661
      mentalis: 0.5078
      orbicularis_oris: 0.6724
      orbicularis_marginalis: 0.065
      jaw_mm: 2.4067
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
    residual_mm: 0.2959
    token_spread_mm: 1.6981
    class: nn
    u:
      levator_labii_superioris: 0.1021
      zygomaticus_major: 0.1013
      levator_anguli_oris: 0.0038
      risorius: 0.1411
      depressor_labii_inferioris: 0.849
      orbicularis_oris: 0.2799
      orbicularis_marginalis: 0.2428
      jaw_mm: 3.4854
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.8341
      zygomaticus_major: 0.3513
      risorius: 0.0416
      depressor_labii_inferioris: 0.773
      jaw_mm: 5.448
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.6394
    token_spread_mm: 1.1773
    class: oh
    u:
      levator_labii_superioris: 0.5401
      risorius: 0.0095
      depressor_anguli_oris: 0.365
      depressor_labii_inferioris: 0.3414
      orbicularis_oris: 0.0174
      jaw_mm: 5.0692
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.5401
      risorius: 0.0095
      depressor_anguli_oris: 0.365
      depressor_labii_inferioris: 0.3414
      orbicularis_oris: 0.0174
      jaw_mm: 5.0692
  P:
    source: 'fitted: GRID s1 fitting set'
    tokens: 106
    residual_mm: 0.583
    token_spread_mm: 1.0179
    class: PP
    u:
      zygomaticus_major: 0.0809
      levator_anguli_oris: 0.0657
      buccinator: 0.0377
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.1123
      orbicularis_marginalis: 0.404
      jaw_mm: 5.4151
  R:
    source: 'fitted: GRID s1 fitting set'
    tokens: 168
    residual_mm: 0.7798
    token_spread_mm: 1.3581
    class: RR
    u:
      risorius: 0.0374
      depressor_anguli_oris: 0.0704
      depressor_labii_inferioris: 0.9631
      orbicularis_oris: 0.3217
      orbicularis_marginalis: 0.2856
      jaw_mm: 3.3983
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 3.2397
    token_spread_mm: 1.4703
    class: SS
    u:
      levator_labii_superioris: 0.5164
      zygomaticus_major: 0.5505
      levator_anguli_oris: 0.3035
      mentalis: 0.5966
      orbicularis_marginalis: 0.033
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9424
      zygomaticus_major: 0.0438
      risorius: 0.163
      depressor_labii_inferioris: 0.8355
      orbicularis_oris: 0.0077
      jaw_mm: 5.7923
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 1.5576
    token_spread_mm: 1.8637
    class: DD
    u:
      levator_labii_superioris: 0.7464
      risorius: 0.3294
      depressor_anguli_oris: 0.0358
      depressor_labii_inferioris: 0.8884
      jaw_mm: 8.8066
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 1.0725
    token_spread_mm: 0.7457
    class: TH
    u:
      levator_labii_superioris: 1.0
      zygomaticus_major: 0.3754
      levator_anguli_oris: 0.0012
      mentalis: 0.3426
      orbicularis_oris: 0.0979
      orbicularis_marginalis: 0.0852
  UH:
    source: class ou from UW
    class: ou
    u:
      levator_labii_superioris: 0.1502
      depressor_anguli_oris: 0.0218
      depressor_labii_inferioris: 0.6842
      orbicularis_oris: 0.2112
      jaw_mm: 3.1448
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.989
    token_spread_mm: 1.3636
    class: ou
    u:
      levator_labii_superioris: 0.1502
      depressor_anguli_oris: 0.0218
      depressor_labii_inferioris: 0.6842
      orbicularis_oris: 0.2112
      jaw_mm: 3.1448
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
    residual_mm: 1.1266
    token_spread_mm: 1.2241
    class: ou
    u:
      depressor_anguli_oris: 0.0451
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2473
      orbicularis_marginalis: 0.2441
      jaw_mm: 2.7969
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.5818
    token_spread_mm: 0.8781
    class: ih
    u:
      levator_labii_superioris: 0.2523
      risorius: 0.0814
      depressor_anguli_oris: 0.471
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0416
      jaw_mm: 4.5764
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.5041
    token_spread_mm: 1.3184
    class: SS
    u:
      levator_labii_superioris: 0.7408
      levator_anguli_oris: 0.0001
      risorius: 0.0211
      depressor_anguli_oris: 0.0292
      jaw_mm: 2.0052
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9424
      zygomaticus_major: 0.0438
      risorius: 0.163
      depressor_labii_inferioris: 0.8355
      orbicularis_oris: 0.0077
      jaw_mm: 5.7923
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

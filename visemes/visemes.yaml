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
    bilabial_extra_lead_s: 0.05
    release_lead_s: 0.06
    release_share: 0.5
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
      shift_s: 0.0362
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
      shift_s: 0.0393
      tokens: 6
    CH ou:
      shift_s: -0.02
      tokens: 2
    DD CH:
      shift_s: 0.0508
      tokens: 3
    DD DD:
      shift_s: 0.0137
      tokens: 5
    DD E:
      shift_s: 0.018
      tokens: 18
    DD FF:
      shift_s: 0.01
      tokens: 2
    DD PP:
      shift_s: 0.0328
      tokens: 45
    DD RR:
      shift_s: 0.0003
      tokens: 12
    DD SS:
      shift_s: -0.0153
      tokens: 6
    DD aa:
      shift_s: 0.0575
      tokens: 31
    DD ih:
      shift_s: 0.0339
      tokens: 47
    DD kk:
      shift_s: 0.0472
      tokens: 19
    DD nn:
      shift_s: 0.0073
      tokens: 14
    DD oh:
      shift_s: -0.0025
      tokens: 2
    DD ou:
      shift_s: 0.0243
      tokens: 59
    DD sil:
      shift_s: 0.0178
      tokens: 1
    E CH:
      shift_s: 0.0009
      tokens: 6
    E DD:
      shift_s: 0.0433
      tokens: 125
    E E:
      shift_s: 0.0311
      tokens: 1
    E FF:
      shift_s: 0.0393
      tokens: 35
    E PP:
      shift_s: 0.0378
      tokens: 19
    E RR:
      shift_s: -0.0009
      tokens: 13
    E SS:
      shift_s: 0.0467
      tokens: 69
    E TH:
      shift_s: 0.0075
      tokens: 2
    E kk:
      shift_s: 0.0346
      tokens: 18
    E nn:
      shift_s: -0.0045
      tokens: 68
    E ou:
      shift_s: -0.0204
      tokens: 15
    FF DD:
      shift_s: 0.0378
      tokens: 1
    FF E:
      shift_s: 0.01
      tokens: 1
    FF FF:
      shift_s: 0.0338
      tokens: 2
    FF SS:
      shift_s: 0.0563
      tokens: 13
    FF TH:
      shift_s: 0.0344
      tokens: 1
    FF aa:
      shift_s: 0.0194
      tokens: 54
    FF ih:
      shift_s: 0.0064
      tokens: 8
    FF oh:
      shift_s: 0.0486
      tokens: 22
    PP DD:
      shift_s: 0.0267
      tokens: 1
    PP FF:
      shift_s: 0.0037
      tokens: 2
    PP SS:
      shift_s: 0.0363
      tokens: 2
    PP aa:
      shift_s: 0.0193
      tokens: 47
    PP ih:
      shift_s: 0.0056
      tokens: 66
    PP nn:
      shift_s: 0.0137
      tokens: 144
    PP ou:
      shift_s: 0.0012
      tokens: 2
    RR DD:
      shift_s: -0.0044
      tokens: 1
    RR E:
      shift_s: -0.006
      tokens: 49
    RR FF:
      shift_s: 0.015
      tokens: 2
    RR PP:
      shift_s: 0.0229
      tokens: 10
    RR SS:
      shift_s: 0.0
      tokens: 1
    RR ih:
      shift_s: 0.02
      tokens: 70
    RR nn:
      shift_s: -0.0247
      tokens: 15
    RR oh:
      shift_s: 0.0679
      tokens: 18
    RR ou:
      shift_s: 0.0363
      tokens: 2
    SS DD:
      shift_s: 0.0556
      tokens: 1
    SS E:
      shift_s: 0.0275
      tokens: 76
    SS FF:
      shift_s: 0.0436
      tokens: 3
    SS PP:
      shift_s: 0.0573
      tokens: 20
    SS RR:
      shift_s: -0.0038
      tokens: 13
    SS SS:
      shift_s: 0.0272
      tokens: 3
    SS TH:
      shift_s: 0.02
      tokens: 1
    SS ih:
      shift_s: 0.0032
      tokens: 58
    SS kk:
      shift_s: 0.0516
      tokens: 13
    SS nn:
      shift_s: 0.0009
      tokens: 16
    SS ou:
      shift_s: -0.0218
      tokens: 64
    SS sil:
      shift_s: 0.0739
      tokens: 46
    TH CH:
      shift_s: 0.0414
      tokens: 4
    TH DD:
      shift_s: 0.0172
      tokens: 4
    TH E:
      shift_s: 0.0204
      tokens: 14
    TH FF:
      shift_s: 0.0
      tokens: 1
    TH PP:
      shift_s: 0.0276
      tokens: 5
    TH RR:
      shift_s: 0.0365
      tokens: 17
    TH SS:
      shift_s: 0.002
      tokens: 3
    TH aa:
      shift_s: 0.0163
      tokens: 2
    TH ih:
      shift_s: 0.0242
      tokens: 5
    TH kk:
      shift_s: 0.0344
      tokens: 4
    TH oh:
      shift_s: -0.0075
      tokens: 2
    TH ou:
      shift_s: 0.0238
      tokens: 2
    aa CH:
      shift_s: 0.0096
      tokens: 3
    aa DD:
      shift_s: 0.0233
      tokens: 108
    aa E:
      shift_s: 0.0757
      tokens: 17
    aa FF:
      shift_s: 0.0359
      tokens: 24
    aa PP:
      shift_s: 0.0184
      tokens: 6
    aa RR:
      shift_s: 0.0129
      tokens: 9
    aa SS:
      shift_s: -0.0097
      tokens: 10
    aa TH:
      shift_s: -0.0028
      tokens: 4
    aa aa:
      shift_s: 0.1254
      tokens: 6
    aa ih:
      shift_s: 0.0552
      tokens: 4
    aa kk:
      shift_s: 0.0161
      tokens: 50
    aa nn:
      shift_s: 0.0152
      tokens: 60
    aa ou:
      shift_s: 0.0032
      tokens: 3
    aa sil:
      shift_s: -0.1335
      tokens: 57
    ih DD:
      shift_s: -0.0144
      tokens: 8
    ih E:
      shift_s: 0.045
      tokens: 9
    ih FF:
      shift_s: 0.0217
      tokens: 14
    ih RR:
      shift_s: 0.0237
      tokens: 18
    ih SS:
      shift_s: 0.0061
      tokens: 81
    ih TH:
      shift_s: 0.0126
      tokens: 53
    ih aa:
      shift_s: 0.0477
      tokens: 8
    ih kk:
      shift_s: 0.0512
      tokens: 22
    ih nn:
      shift_s: 0.0261
      tokens: 161
    ih ou:
      shift_s: 0.0123
      tokens: 21
    kk E:
      shift_s: 0.0195
      tokens: 56
    kk RR:
      shift_s: 0.0128
      tokens: 53
    kk SS:
      shift_s: 0.0118
      tokens: 28
    kk ih:
      shift_s: 0.0376
      tokens: 8
    nn CH:
      shift_s: 0.0198
      tokens: 5
    nn DD:
      shift_s: 0.0625
      tokens: 9
    nn E:
      shift_s: 0.0108
      tokens: 118
    nn FF:
      shift_s: 0.0034
      tokens: 8
    nn PP:
      shift_s: -0.0385
      tokens: 26
    nn RR:
      shift_s: -0.0403
      tokens: 11
    nn SS:
      shift_s: 0.0422
      tokens: 40
    nn aa:
      shift_s: -0.0104
      tokens: 124
    nn ih:
      shift_s: 0.0071
      tokens: 62
    nn kk:
      shift_s: 0.0314
      tokens: 19
    nn nn:
      shift_s: 0.019
      tokens: 1
    nn oh:
      shift_s: -0.01
      tokens: 2
    nn ou:
      shift_s: 0.0284
      tokens: 75
    nn sil:
      shift_s: 0.0726
      tokens: 97
    oh FF:
      shift_s: 0.0156
      tokens: 3
    oh PP:
      shift_s: 0.0236
      tokens: 9
    oh RR:
      shift_s: -0.0064
      tokens: 22
    oh SS:
      shift_s: -0.0212
      tokens: 3
    oh nn:
      shift_s: -0.0198
      tokens: 9
    ou DD:
      shift_s: 0.0511
      tokens: 1
    ou E:
      shift_s: -0.0012
      tokens: 3
    ou FF:
      shift_s: 0.0167
      tokens: 4
    ou PP:
      shift_s: 0.0403
      tokens: 24
    ou SS:
      shift_s: 0.0156
      tokens: 3
    ou TH:
      shift_s: 0.0133
      tokens: 1
    ou aa:
      shift_s: 0.0022
      tokens: 89
    ou ih:
      shift_s: 0.0268
      tokens: 61
    ou nn:
      shift_s: -0.0148
      tokens: 59
    ou ou:
      shift_s: 0.022
      tokens: 9
    sil PP:
      shift_s: -0.1053
      tokens: 100
    sil SS:
      shift_s: -0.0143
      tokens: 51
    sil nn:
      shift_s: 0.0691
      tokens: 50
visemes:
  AA:
    source: 'fitted: GRID s1 fitting set'
    tokens: 9
    residual_mm: 2.6215
    token_spread_mm: 1.0005
    class: aa
    u:
      levator_labii_superioris: 0.4549
      zygomaticus_major: 0.0289
      risorius: 0.1639
      depressor_anguli_oris: 0.1025
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.009
      jaw_mm: 13.0051
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.5202
    token_spread_mm: 1.3554
    class: aa
    u:
      zygomaticus_major: 0.0173
      risorius: 0.1657
      depressor_anguli_oris: 0.0897
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2264
      orbicularis_marginalis: 0.0247
      jaw_mm: 6.6956
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.7647
    token_spread_mm: 1.5172
    class: aa
    u:
      levator_labii_superioris: 0.7825
      zygomaticus_major: 0.1171
      levator_anguli_oris: 0.0006
      risorius: 0.0278
      depressor_labii_inferioris: 0.8082
      orbicularis_oris: 0.1319
      jaw_mm: 5.5205
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 2.1138
    token_spread_mm: 1.3083
    class: oh
    u:
      levator_labii_superioris: 0.5069
      depressor_anguli_oris: 0.0562
      depressor_labii_inferioris: 0.9833
      orbicularis_oris: 0.2268
      jaw_mm: 6.8013
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.564
    token_spread_mm: 1.3836
    class: aa
    u:
      levator_labii_superioris: 0.8061
      zygomaticus_major: 0.1941
      risorius: 0.1378
      depressor_labii_inferioris: 0.7912
      orbicularis_oris: 0.0355
      jaw_mm: 6.0148
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 0.9411
    token_spread_mm: 1.439
    class: aa
    u:
      levator_labii_superioris: 0.6114
      zygomaticus_major: 0.0001
      risorius: 0.2384
      depressor_anguli_oris: 0.0806
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0347
      jaw_mm: 11.5755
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
    residual_mm: 1.3519
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.9267
      zygomaticus_major: 0.0469
      risorius: 0.1612
      depressor_labii_inferioris: 0.8366
      orbicularis_oris: 0.0142
      jaw_mm: 5.6262
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.4182
    token_spread_mm: 1.7839
    class: DD
    u:
      levator_labii_superioris: 0.0311
      risorius: 0.199
      depressor_anguli_oris: 0.2896
      depressor_labii_inferioris: 0.7536
      orbicularis_oris: 0.1384
      jaw_mm: 4.4379
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 1.2464
    token_spread_mm: 1.1015
    class: TH
    u:
      levator_labii_superioris: 0.7503
      mentalis: 0.7207
      orbicularis_oris: 0.2415
      orbicularis_marginalis: 0.0459
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.7787
    token_spread_mm: 1.5656
    class: E
    u:
      levator_labii_superioris: 0.7413
      zygomaticus_major: 0.0578
      risorius: 0.1637
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0186
      jaw_mm: 7.573
  ER:
    source: class RR from R
    class: RR
    u:
      risorius: 0.038
      depressor_anguli_oris: 0.07
      depressor_labii_inferioris: 0.9668
      orbicularis_oris: 0.3192
      orbicularis_marginalis: 0.2868
      jaw_mm: 3.4146
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 1.8766
    token_spread_mm: 1.2835
    class: E
    u:
      levator_labii_superioris: 0.6119
      zygomaticus_major: 0.4052
      risorius: 0.1582
      depressor_labii_inferioris: 0.8246
      jaw_mm: 10.9846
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
    residual_mm: 0.3218
    token_spread_mm: 1.6977
    class: kk
    u:
      levator_labii_superioris: 0.3917
      levator_anguli_oris: 0.2025
      mentalis: 0.0983
      orbicularis_marginalis: 0.0346
      jaw_mm: 2.0182
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.7825
      zygomaticus_major: 0.1171
      levator_anguli_oris: 0.0006
      risorius: 0.0278
      depressor_labii_inferioris: 0.8082
      orbicularis_oris: 0.1319
      jaw_mm: 5.5205
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 0.784
    token_spread_mm: 1.568
    class: ih
    u:
      levator_labii_superioris: 0.8196
      risorius: 0.2109
      depressor_anguli_oris: 0.0333
      depressor_labii_inferioris: 0.895
      orbicularis_oris: 0.0205
      jaw_mm: 6.3623
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 1.0032
    token_spread_mm: 1.2042
    class: ih
    u:
      levator_labii_superioris: 0.7958
      zygomaticus_major: 0.0797
      risorius: 0.2515
      depressor_labii_inferioris: 0.873
      jaw_mm: 6.1992
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 1.0683
    token_spread_mm: 0.8796
    class: CH
    u:
      levator_labii_superioris: 0.6211
      risorius: 0.0078
      depressor_anguli_oris: 0.3249
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0231
      jaw_mm: 5.2345
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 1.6942
    token_spread_mm: 1.1197
    class: kk
    u:
      levator_labii_superioris: 0.83
      zygomaticus_major: 0.356
      risorius: 0.0411
      depressor_labii_inferioris: 0.7729
      jaw_mm: 5.241
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 1.1439
    token_spread_mm: 1.6154
    class: nn
    u:
      levator_labii_superioris: 0.0004
      depressor_anguli_oris: 0.0772
      mentalis: 0.5029
      orbicularis_oris: 0.679
      orbicularis_marginalis: 0.0615
      jaw_mm: 2.405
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
    residual_mm: 0.2927
    token_spread_mm: 1.6954
    class: nn
    u:
      levator_labii_superioris: 0.0979
      zygomaticus_major: 0.1017
      levator_anguli_oris: 0.002
      risorius: 0.1408
      buccinator: 0.0004
      depressor_anguli_oris: 0.0002
      depressor_labii_inferioris: 0.8556
      orbicularis_oris: 0.2806
      orbicularis_marginalis: 0.2402
      jaw_mm: 3.4695
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.83
      zygomaticus_major: 0.356
      risorius: 0.0411
      depressor_labii_inferioris: 0.7729
      jaw_mm: 5.241
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.6604
    token_spread_mm: 1.1775
    class: oh
    u:
      levator_labii_superioris: 0.5528
      risorius: 0.0347
      depressor_anguli_oris: 0.3645
      depressor_labii_inferioris: 0.3994
      orbicularis_oris: 0.0526
      jaw_mm: 5.0727
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.5528
      risorius: 0.0347
      depressor_anguli_oris: 0.3645
      depressor_labii_inferioris: 0.3994
      orbicularis_oris: 0.0526
      jaw_mm: 5.0727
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
    residual_mm: 0.7731
    token_spread_mm: 1.3573
    class: RR
    u:
      risorius: 0.038
      depressor_anguli_oris: 0.07
      depressor_labii_inferioris: 0.9668
      orbicularis_oris: 0.3192
      orbicularis_marginalis: 0.2868
      jaw_mm: 3.4146
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 3.0737
    token_spread_mm: 1.4835
    class: SS
    u:
      levator_labii_superioris: 0.8142
      zygomaticus_major: 0.4728
      levator_anguli_oris: 0.0001
      mentalis: 0.656
      orbicularis_marginalis: 0.057
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9267
      zygomaticus_major: 0.0469
      risorius: 0.1612
      depressor_labii_inferioris: 0.8366
      orbicularis_oris: 0.0142
      jaw_mm: 5.6262
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 1.5991
    token_spread_mm: 1.8607
    class: DD
    u:
      levator_labii_superioris: 0.7482
      risorius: 0.3371
      depressor_anguli_oris: 0.0247
      depressor_labii_inferioris: 0.89
      jaw_mm: 8.8903
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 1.0946
    token_spread_mm: 0.7457
    class: TH
    u:
      levator_labii_superioris: 1.0
      zygomaticus_major: 0.3769
      levator_anguli_oris: 0.0014
      mentalis: 0.3577
      orbicularis_oris: 0.0898
      orbicularis_marginalis: 0.0844
  UH:
    source: class ou from UW
    class: ou
    u:
      levator_labii_superioris: 0.1766
      depressor_anguli_oris: 0.0244
      depressor_labii_inferioris: 0.6821
      orbicularis_oris: 0.205
      jaw_mm: 3.14
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.9859
    token_spread_mm: 1.3574
    class: ou
    u:
      levator_labii_superioris: 0.1766
      depressor_anguli_oris: 0.0244
      depressor_labii_inferioris: 0.6821
      orbicularis_oris: 0.205
      jaw_mm: 3.14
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
    residual_mm: 1.1403
    token_spread_mm: 1.2243
    class: ou
    u:
      depressor_anguli_oris: 0.0477
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2501
      orbicularis_marginalis: 0.2419
      jaw_mm: 2.7558
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.5837
    token_spread_mm: 0.8781
    class: ih
    u:
      levator_labii_superioris: 0.219
      risorius: 0.0797
      depressor_anguli_oris: 0.4788
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0461
      jaw_mm: 4.569
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.5066
    token_spread_mm: 1.2843
    class: SS
    u:
      levator_labii_superioris: 0.7396
      risorius: 0.0198
      depressor_anguli_oris: 0.0259
      jaw_mm: 1.9926
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9267
      zygomaticus_major: 0.0469
      risorius: 0.1612
      depressor_labii_inferioris: 0.8366
      orbicularis_oris: 0.0142
      jaw_mm: 5.6262
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

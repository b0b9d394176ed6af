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
  synthesis_correction: 'then one round of analysis by synthesis: the model driven by the fitted vectors through the default
    coarticulation over the fitting set, per-phoneme corrections of the key postures fitted to its error through the blend
    (P B M F V unchanged), and the vectors fitted again to their postures plus the corrections; residual_mm is to that target'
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
    residual_mm: 2.2856
    token_spread_mm: 1.0005
    class: aa
    u:
      levator_labii_superioris: 0.5695
      zygomaticus_major: 0.0507
      risorius: 0.1768
      depressor_anguli_oris: 0.093
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.013
      jaw_mm: 13.6406
  AE:
    source: 'fitted: GRID s1 fitting set'
    tokens: 53
    residual_mm: 0.5
    token_spread_mm: 1.3554
    class: aa
    u:
      zygomaticus_major: 0.0205
      risorius: 0.1661
      depressor_anguli_oris: 0.0874
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.2529
      orbicularis_marginalis: 0.0549
      jaw_mm: 6.5102
  AH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 90
    residual_mm: 0.8444
    token_spread_mm: 1.5172
    class: aa
    u:
      levator_labii_superioris: 0.8203
      zygomaticus_major: 0.0941
      risorius: 0.0021
      depressor_labii_inferioris: 0.9282
      orbicularis_oris: 0.0777
      jaw_mm: 6.4435
  AO:
    source: 'fitted: GRID s1 fitting set'
    tokens: 22
    residual_mm: 2.1314
    token_spread_mm: 1.3083
    class: oh
    u:
      levator_labii_superioris: 0.3405
      depressor_anguli_oris: 0.1789
      depressor_labii_inferioris: 0.9221
      orbicularis_oris: 0.2793
      jaw_mm: 9.3247
  AW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 57
    residual_mm: 0.5544
    token_spread_mm: 1.3836
    class: aa
    u:
      levator_labii_superioris: 0.8092
      zygomaticus_major: 0.1807
      risorius: 0.1562
      depressor_labii_inferioris: 0.7602
      orbicularis_oris: 0.0469
      jaw_mm: 6.038
  AY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 152
    residual_mm: 1.0907
    token_spread_mm: 1.439
    class: aa
    u:
      levator_labii_superioris: 0.6984
      risorius: 0.2378
      depressor_anguli_oris: 0.0635
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0002
      jaw_mm: 13.2138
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
    residual_mm: 1.023
    token_spread_mm: 1.0994
    class: CH
    u:
      levator_labii_superioris: 0.9673
      risorius: 0.2383
      depressor_labii_inferioris: 0.7944
      jaw_mm: 6.1516
  D:
    source: 'fitted: GRID s1 fitting set'
    tokens: 58
    residual_mm: 0.3762
    token_spread_mm: 1.7839
    class: DD
    u:
      risorius: 0.1675
      depressor_anguli_oris: 0.489
      depressor_labii_inferioris: 0.8273
      orbicularis_oris: 0.0518
      orbicularis_marginalis: 0.0315
      jaw_mm: 4.1822
  DH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 46
    residual_mm: 1.8867
    token_spread_mm: 1.1015
    class: TH
    u:
      levator_labii_superioris: 0.7655
      mentalis: 0.4756
      orbicularis_oris: 0.351
      orbicularis_marginalis: 0.0568
  EH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 218
    residual_mm: 0.8929
    token_spread_mm: 1.5656
    class: E
    u:
      levator_labii_superioris: 0.7297
      zygomaticus_major: 0.0602
      risorius: 0.1712
      depressor_labii_inferioris: 1.0
      orbicularis_oris: 0.0195
      jaw_mm: 8.6797
  ER:
    source: class RR from R
    class: RR
    u:
      depressor_anguli_oris: 0.1147
      depressor_labii_inferioris: 0.7336
      orbicularis_oris: 0.2502
      orbicularis_marginalis: 0.2412
      jaw_mm: 2.909
  EY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 153
    residual_mm: 2.0231
    token_spread_mm: 1.2835
    class: E
    u:
      levator_labii_superioris: 0.5755
      zygomaticus_major: 0.4157
      risorius: 0.1846
      depressor_labii_inferioris: 0.8243
      jaw_mm: 12.518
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
    residual_mm: 0.2837
    token_spread_mm: 1.6977
    class: kk
    u:
      levator_labii_superioris: 0.3898
      levator_anguli_oris: 0.2682
      depressor_labii_inferioris: 0.3932
      mentalis: 0.2847
      orbicularis_oris: 0.0102
      jaw_mm: 1.4313
  HH:
    source: next vowel (resolved in the control schedule)
    u:
      levator_labii_superioris: 0.8203
      zygomaticus_major: 0.0941
      risorius: 0.0021
      depressor_labii_inferioris: 0.9282
      orbicularis_oris: 0.0777
      jaw_mm: 6.4435
  IH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 188
    residual_mm: 1.0678
    token_spread_mm: 1.568
    class: ih
    u:
      levator_labii_superioris: 0.8303
      risorius: 0.2208
      depressor_anguli_oris: 0.0165
      depressor_labii_inferioris: 0.9324
      jaw_mm: 8.0942
  IY:
    source: 'fitted: GRID s1 fitting set'
    tokens: 192
    residual_mm: 1.22
    token_spread_mm: 1.2042
    class: ih
    u:
      levator_labii_superioris: 0.7676
      zygomaticus_major: 0.1165
      risorius: 0.254
      depressor_labii_inferioris: 0.8619
      jaw_mm: 7.5429
  JH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.9056
    token_spread_mm: 0.8796
    class: CH
    u:
      levator_labii_superioris: 0.615
      depressor_anguli_oris: 0.3132
      depressor_labii_inferioris: 0.9995
      orbicularis_oris: 0.0361
      jaw_mm: 4.578
  K:
    source: 'fitted: GRID s1 fitting set'
    tokens: 44
    residual_mm: 1.3445
    token_spread_mm: 1.1197
    class: kk
    u:
      levator_labii_superioris: 0.6873
      zygomaticus_major: 0.5205
      levator_anguli_oris: 0.2314
      depressor_labii_inferioris: 0.5607
      jaw_mm: 5.2178
  L:
    source: 'fitted: GRID s1 fitting set'
    tokens: 203
    residual_mm: 1.9452
    token_spread_mm: 1.6154
    class: nn
    u:
      depressor_anguli_oris: 0.2888
      depressor_labii_inferioris: 0.1642
      orbicularis_oris: 0.7671
      orbicularis_marginalis: 0.0127
      jaw_mm: 4.936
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
    residual_mm: 0.2863
    token_spread_mm: 1.6954
    class: nn
    u:
      levator_labii_superioris: 0.2042
      zygomaticus_major: 0.0722
      levator_anguli_oris: 0.0195
      risorius: 0.0848
      buccinator: 0.0058
      depressor_anguli_oris: 0.0002
      depressor_labii_inferioris: 0.5627
      orbicularis_oris: 0.1558
      orbicularis_marginalis: 0.2668
      jaw_mm: 3.3406
  NG:
    source: class kk from K
    class: kk
    u:
      levator_labii_superioris: 0.6873
      zygomaticus_major: 0.5205
      levator_anguli_oris: 0.2314
      depressor_labii_inferioris: 0.5607
      jaw_mm: 5.2178
  OW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 24
    residual_mm: 0.6366
    token_spread_mm: 1.1775
    class: oh
    u:
      levator_labii_superioris: 0.5681
      risorius: 0.0728
      depressor_anguli_oris: 0.2887
      depressor_labii_inferioris: 0.5242
      orbicularis_oris: 0.1058
      jaw_mm: 5.2725
  OY:
    source: class oh from OW
    class: oh
    u:
      levator_labii_superioris: 0.5681
      risorius: 0.0728
      depressor_anguli_oris: 0.2887
      depressor_labii_inferioris: 0.5242
      orbicularis_oris: 0.1058
      jaw_mm: 5.2725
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
    residual_mm: 0.7922
    token_spread_mm: 1.3573
    class: RR
    u:
      depressor_anguli_oris: 0.1147
      depressor_labii_inferioris: 0.7336
      orbicularis_oris: 0.2502
      orbicularis_marginalis: 0.2412
      jaw_mm: 2.909
  S:
    source: 'fitted: GRID s1 fitting set'
    tokens: 240
    residual_mm: 1.3611
    token_spread_mm: 1.4835
    class: SS
    u:
      levator_labii_superioris: 0.9843
      zygomaticus_major: 0.2355
      levator_anguli_oris: 0.0083
      depressor_labii_inferioris: 0.1751
      mentalis: 0.2351
      orbicularis_oris: 0.1808
      jaw_mm: 0.6041
  SH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9673
      risorius: 0.2383
      depressor_labii_inferioris: 0.7944
      jaw_mm: 6.1516
  T:
    source: 'fitted: GRID s1 fitting set'
    tokens: 206
    residual_mm: 0.8502
    token_spread_mm: 1.8607
    class: DD
    u:
      levator_labii_superioris: 0.9997
      zygomaticus_major: 0.0864
      risorius: 0.4033
      buccinator: 0.0006
      depressor_anguli_oris: 0.0001
      depressor_labii_inferioris: 0.3022
      mentalis: 0.0848
      orbicularis_oris: 0.0615
      jaw_mm: 5.0051
  TH:
    source: 'fitted: GRID s1 fitting set'
    tokens: 17
    residual_mm: 1.9859
    token_spread_mm: 0.7457
    class: TH
    u:
      levator_labii_superioris: 0.8505
      zygomaticus_major: 0.4816
      mentalis: 0.6058
      orbicularis_marginalis: 0.0622
  UH:
    source: class ou from UW
    class: ou
    u:
      levator_labii_superioris: 0.1864
      depressor_anguli_oris: 0.043
      depressor_labii_inferioris: 0.8038
      orbicularis_oris: 0.232
      jaw_mm: 2.9775
  UW:
    source: 'fitted: GRID s1 fitting set'
    tokens: 130
    residual_mm: 0.9969
    token_spread_mm: 1.3574
    class: ou
    u:
      levator_labii_superioris: 0.1864
      depressor_anguli_oris: 0.043
      depressor_labii_inferioris: 0.8038
      orbicularis_oris: 0.232
      jaw_mm: 2.9775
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
    residual_mm: 1.0797
    token_spread_mm: 1.2243
    class: ou
    u:
      levator_anguli_oris: 0.0005
      depressor_anguli_oris: 0.0264
      depressor_labii_inferioris: 1.0
      mentalis: 0.1417
      orbicularis_oris: 0.2488
      orbicularis_marginalis: 0.1829
      jaw_mm: 1.0373
  Y:
    source: 'fitted: GRID s1 fitting set'
    tokens: 15
    residual_mm: 0.6057
    token_spread_mm: 0.8781
    class: ih
    u:
      levator_labii_superioris: 0.2417
      risorius: 0.0526
      depressor_anguli_oris: 0.4764
      depressor_labii_inferioris: 0.6128
      jaw_mm: 4.2485
  Z:
    source: 'fitted: GRID s1 fitting set'
    tokens: 74
    residual_mm: 0.4953
    token_spread_mm: 1.2843
    class: SS
    u:
      levator_labii_superioris: 0.7748
      risorius: 0.0067
      depressor_anguli_oris: 0.0055
      orbicularis_oris: 0.0128
      orbicularis_marginalis: 0.0581
      jaw_mm: 1.9554
  ZH:
    source: class CH from CH
    class: CH
    u:
      levator_labii_superioris: 0.9673
      risorius: 0.2383
      depressor_labii_inferioris: 0.7944
      jaw_mm: 6.1516
  sil:
    source: 'rest (zero vector: the model''s rest shape is fitted to each utterance''s rest frames)'
    class: sil
    u: {}

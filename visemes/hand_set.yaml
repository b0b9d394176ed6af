# Viseme table: one input vector per ARPAbet phoneme plus silence.
# Hand-set from phonetic descriptions of English lip and jaw postures (source: hand-set), to be
# replaced by vectors fitted to GRID s1 (issue 3).  Read through synth.articulation.visemes.load_visemes,
# which checks every control name and range against the muscle model.
# Controls not listed are 0 (relaxed); jaw_mm is the jaw opening in millimetres.
format: musclemouth-visemes
version: 1
generated_by: hand-written
visemes:
  sil: {source: hand-set, u: {}}
  # bilabials: lips pressed together (mentalis lifts the lower lip, orbicularis seals)
  P:  {source: hand-set, u: {mentalis: 0.35, orbicularis_oris: 0.4}}
  B:  {source: hand-set, u: {mentalis: 0.35, orbicularis_oris: 0.4}}
  M:  {source: hand-set, u: {mentalis: 0.3, orbicularis_oris: 0.35}}
  # labiodentals: lower lip tucked up against the upper incisors, upper lip lifted
  F:  {source: hand-set, u: {levator_labii_superioris: 0.7, mentalis: 0.5, depressor_anguli_oris: 0.1, jaw_mm: 2.5}}
  V:  {source: hand-set, u: {levator_labii_superioris: 0.7, mentalis: 0.5, depressor_anguli_oris: 0.1, jaw_mm: 2.5}}
  # dentals, alveolars: teeth nearly together, lips slightly apart and spread
  TH: {source: hand-set, u: {levator_labii_superioris: 0.2, depressor_labii_inferioris: 0.3, jaw_mm: 4.0}}
  DH: {source: hand-set, u: {levator_labii_superioris: 0.2, depressor_labii_inferioris: 0.3, jaw_mm: 4.0}}
  T:  {source: hand-set, u: {risorius: 0.25, depressor_labii_inferioris: 0.2, jaw_mm: 3.0}}
  D:  {source: hand-set, u: {risorius: 0.25, depressor_labii_inferioris: 0.2, jaw_mm: 3.0}}
  N:  {source: hand-set, u: {risorius: 0.2, depressor_labii_inferioris: 0.2, jaw_mm: 3.0}}
  L:  {source: hand-set, u: {risorius: 0.15, depressor_labii_inferioris: 0.25, jaw_mm: 4.5}}
  S:  {source: hand-set, u: {risorius: 0.35, depressor_labii_inferioris: 0.25, jaw_mm: 2.0}}
  Z:  {source: hand-set, u: {risorius: 0.35, depressor_labii_inferioris: 0.25, jaw_mm: 2.0}}
  # velars: lips neutral, jaw moderately open
  K:  {source: hand-set, u: {depressor_labii_inferioris: 0.2, jaw_mm: 5.0}}
  G:  {source: hand-set, u: {depressor_labii_inferioris: 0.2, jaw_mm: 5.0}}
  NG: {source: hand-set, u: {depressor_labii_inferioris: 0.2, jaw_mm: 4.5}}
  # postalveolars: lips rounded and flared
  CH: {source: hand-set, u: {orbicularis_oris: 0.55, levator_labii_superioris: 0.35, depressor_labii_inferioris: 0.35, jaw_mm: 3.0}}
  JH: {source: hand-set, u: {orbicularis_oris: 0.55, levator_labii_superioris: 0.35, depressor_labii_inferioris: 0.35, jaw_mm: 3.0}}
  SH: {source: hand-set, u: {orbicularis_oris: 0.55, levator_labii_superioris: 0.35, depressor_labii_inferioris: 0.35, jaw_mm: 3.0}}
  ZH: {source: hand-set, u: {orbicularis_oris: 0.55, levator_labii_superioris: 0.35, depressor_labii_inferioris: 0.35, jaw_mm: 3.0}}
  # approximants
  R:  {source: hand-set, u: {orbicularis_oris: 0.55, levator_labii_superioris: 0.2, jaw_mm: 3.0}}
  W:  {source: hand-set, u: {orbicularis_oris: 0.95, mentalis: 0.2, jaw_mm: 2.5}}
  Y:  {source: hand-set, u: {risorius: 0.5, zygomaticus_major: 0.1, jaw_mm: 2.5}}
  # HH has no shape of its own: the control schedule gives it the next vowel's vector.
  HH: {source: hand-set, u: {depressor_labii_inferioris: 0.2, jaw_mm: 5.0}}
  # vowels
  AA: {source: hand-set, u: {depressor_labii_inferioris: 0.35, levator_labii_superioris: 0.25, jaw_mm: 13.0}}
  AE: {source: hand-set, u: {risorius: 0.3, depressor_labii_inferioris: 0.35, levator_labii_superioris: 0.3, jaw_mm: 11.0}}
  AH: {source: hand-set, u: {depressor_labii_inferioris: 0.25, levator_labii_superioris: 0.15, jaw_mm: 8.0}}
  AO: {source: hand-set, u: {orbicularis_oris: 0.45, depressor_labii_inferioris: 0.2, jaw_mm: 10.0}}
  AW: {source: hand-set, u: {orbicularis_oris: 0.3, depressor_labii_inferioris: 0.3, jaw_mm: 11.0}}
  AY: {source: hand-set, u: {risorius: 0.2, depressor_labii_inferioris: 0.3, levator_labii_superioris: 0.2, jaw_mm: 11.0}}
  EH: {source: hand-set, u: {risorius: 0.4, depressor_labii_inferioris: 0.25, levator_labii_superioris: 0.15, jaw_mm: 7.0}}
  ER: {source: hand-set, u: {orbicularis_oris: 0.5, levator_labii_superioris: 0.15, jaw_mm: 4.0}}
  EY: {source: hand-set, u: {risorius: 0.5, depressor_labii_inferioris: 0.2, jaw_mm: 6.0}}
  IH: {source: hand-set, u: {risorius: 0.5, depressor_labii_inferioris: 0.2, jaw_mm: 5.0}}
  IY: {source: hand-set, u: {risorius: 0.8, zygomaticus_major: 0.2, jaw_mm: 3.0}}
  OW: {source: hand-set, u: {orbicularis_oris: 0.75, jaw_mm: 7.0}}
  OY: {source: hand-set, u: {orbicularis_oris: 0.6, jaw_mm: 7.0}}
  UH: {source: hand-set, u: {orbicularis_oris: 0.6, jaw_mm: 5.0}}
  UW: {source: hand-set, u: {orbicularis_oris: 0.95, mentalis: 0.15, jaw_mm: 3.0}}

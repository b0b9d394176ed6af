"""A live, streaming face: postures on an external audio clock, phonemes as they arrive.

The design is DECface's (Waters & Levergood 1994): a speech engine emits phonemes with their
timing while it speaks, and the face is driven in real time, locked to the audio clock.
:class:`~synth.stream.animator.Animator` answers "where is every node of the mouth at t?" for whatever t the clock
asks (:meth:`Animator.posture_at`), takes phonemes as the engine emits them
(:meth:`Animator.append`), renders frames one at a time (:meth:`Animator.frames`), and can be
driven directly by control vectors instead (:meth:`Animator.step`, DECface's own interface).

Postures are a function of t alone
----------------------------------
The integrator's sub-steps depend on where a run is stopped (each ``advance_to`` splits its
interval into equal sub-steps), so "advance to wherever the clock says" would make a posture
depend on the clock's history.  Instead the state is integrated along a fixed *grid*,
``t0 + k / grid_hz`` (default 100 Hz), one ``Simulator.advance_to`` per grid interval; the
posture at an instant on the grid (within :data:`GRID_SNAP_S`) is the grid state, and the
posture at any other instant is integrated afresh from the grid state just before it.  So the
clock may jump forward (many grid intervals at once), stall (the same t returns the same
:class:`Posture` object, with no work), or jump back, and the answer is always the same, bit
for bit.  At ``fps == grid_hz`` the postures are exactly :func:`synth.pipeline.postures`'.

Backward jumps and the state cache
----------------------------------
Every ``cache_interval_s`` (rounded to whole grid intervals) the state on the simulation's
frontier is kept in a ring of at most ``max_cached_states`` entries (default 120: the last
30 s at 0.25 s; a state is two (n_bodies, 2) arrays, about 1 KB).  A backward jump resumes from
the latest cached state at or before the target, at most ``cache_interval_s`` of
re-simulation; a jump further back than the oldest cached state re-simulates from the start
(the rest state at ``t0`` is always kept), at a cost proportional to the target time.  The
frontier itself is not moved back, so replaying a stretch and jumping forward again does not
repeat the frontier's work.  Memory is bounded: the ring, two cursors, the last posture and one
Simulator (renewed every cache interval, so its memo of segment constants stays small); frames
are never stored.  What grows is only the input itself (phones and their control schedule).

Look-ahead policy
-----------------
The posture at t depends on the controls up to t, and the controls at t on the phonemes
heard up to some look-ahead after t: a viseme may switch on before its acoustic onset (the
schedule's ``lead_s``; 0 today), and HH takes the next vowel's vector, so a vowel after an HH
is needed from the HH's switch on (a look-ahead of ``lead_s`` plus the HH's length).
``lookahead_s`` (default :data:`DEFAULT_LOOKAHEAD_S`) is the bound the Animator is given for
this: the controls at t are taken to depend only on phones starting by ``t + lookahead_s``.

With phones known up to ``T_known`` (:attr:`~Animator.known_until_s`: the *start* of the latest
appended phone, as its own vector may still depend on the next phone; infinity once the input
is closed with :meth:`~Animator.close`, and for a timeline or schedule given whole),
``posture_at(t)`` is **final** (``Posture.final``) for ``t <= T_known - lookahead_s``
(:attr:`~Animator.final_until_s`): no later input can change it.  For later t it is
**provisional**: simulated with the controls known so far, the last known phone's vector held
(as the batch schedule holds the last phone's), and flagged ``final=False``.

When phones arrive the control schedule is rebuilt and compared with the previous one; every
state from the first instant at which the controls differ on is discarded, and that stretch
is re-simulated from the cached state before it when next asked for, so the postures then
equal the whole timeline's, to the bit.  If each phone arrives at least the model's look-ahead
before it is heard (the clock at t only after the phones starting by ``t + lookahead_s`` are
in), no arrival changes the controls at an instant already asked for: nothing is
re-simulated, and every posture handed out, provisional ones included, was already the batch
posture (the flag is conservative).  A *late* phone changes postures already handed out; they
cannot be recalled, so the face catches up at the next query (:attr:`Animator.stats` counts
``late_phones``; logged at INFO).  A change before the final horizon means the schedule rule
looks further ahead than ``lookahead_s``: counted in ``finals_changed`` and logged as a warning.

Threads: an Animator is not thread-safe; drive it from one thread (the stdin example reads
input in another thread and hands it over through a queue).

Modules
-------
- :mod:`synth.stream.animator`: :class:`~synth.stream.animator.Animator`, the clock, the grid
  of states and the cache;
- :mod:`synth.stream.posture`: what it hands out (:class:`~synth.stream.posture.Posture`) and
  its work counters;
- :mod:`synth.stream.schedule`: the stream's timeline -> schedule rule, rebuilt as phones arrive;
- :mod:`synth.stream.phones`: phones as a speech engine emits them (``Phone``, tuples, the
  timeline JSON's phone objects).
"""

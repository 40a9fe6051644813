"""The steps of :func:`bondlab.vision.unbonded.measure_unbonded`, one concern a module.

* :mod:`.edge` — the levels of a band-averaged profile, its pixel noise, and the blade
  edge with the optical blur measured on it;
* :mod:`.fringes` — the dark and bright fringe extrema, located to sub-pixel precision, and
  the forward model of the locator's bias on chirped, blurred fringes;
* :mod:`.line` — one line: blade edge → fringes → contact point (eq. II.9), with its
  uncertainties (:class:`~.line.LineFit`);
* :mod:`.combine` — the lines combined into ``Lc`` and ``L`` and their uncertainties;
* :mod:`.figure` — the annotated picture.

The public names are those of :mod:`bondlab.vision.unbonded`; everything here works in
pixels along a profile with the blade on the right (docs/physics.md §1, thesis III.3).
"""

"""One OpenCV thread while a session re-solves after an edit.

A re-solve after a keyframe edit makes hundreds of small OpenCV calls: Lucas-Kanade on
crops of a few hundred pixels for one point (the chains from the edited keyframe, the
flow tests of the moved track), template matching in a search window. OpenCV shares
each of them out over its thread pool, whose threads cost more than they save at that
size: on the 2-core machine of ``benchmarks/bench_tracking.py`` one ``lk_step_local``
took 0.61 ms of CPU for 0.37 ms wall on two threads, 0.35 ms for 0.36 ms on one; one
flow test (:func:`livesketch.tracking.visibility.steps_agree` of a single step) 0.44 ms
of CPU for 0.22 ms wall, against 0.16-0.18 ms for the same wall on one. With other work
on the machine the second thread only takes the core from it. The results are the same
(OpenCV splits the work by points and rows, each computed as on one thread).

:func:`single_cv_thread` switches OpenCV to one thread for the body and restores it
after. It is process-wide, as :func:`livesketch.tracking.blas_threads.single_blas_thread`
is: other OpenCV work during the body also runs on one thread.
"""

from __future__ import annotations

import cv2

from livesketch.tracking.one_thread import OneThread

#: ``with single_cv_thread():`` runs the body with OpenCV on one thread (nesting and
#: threads are counted).
single_cv_thread = OneThread(cv2.getNumThreads, cv2.setNumThreads)

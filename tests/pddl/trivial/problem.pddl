; Three places in a row; the only two-step plan is (go a b) (go b c).
(define (problem three-places)
  (:domain trivial)
  (:objects a b c - place)
  (:init (robot-at a) (nav a b) (nav b a) (nav b c) (nav c b))
  (:goal (robot-at c)))

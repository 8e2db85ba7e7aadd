; Two moves are needed, the battery lasts one, and there is no charger.
(define (problem no-charger)
  (:domain battery)
  (:objects a b c - place)
  (:init (robot-at a) (charged) (nav a b) (nav b a) (nav b c) (nav c b))
  (:goal (robot-at c)))

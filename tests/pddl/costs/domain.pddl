; Typed STRIPS with action costs: a move costs the distance between the places.
(define (domain weighted)
  (:requirements :strips :typing :action-costs)
  (:types place)
  (:predicates (robot-at ?p - place) (nav ?from ?to - place))
  (:functions (total-cost) - number (dist ?from ?to - place) - number)
  (:action go
    :parameters (?from ?to - place)
    :precondition (and (robot-at ?from) (nav ?from ?to))
    :effect (and (not (robot-at ?from)) (robot-at ?to)
                 (increase (total-cost) (dist ?from ?to)))))

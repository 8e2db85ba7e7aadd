; Typed STRIPS: a robot moving between places.
(define (domain trivial)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (robot-at ?p - place) (nav ?from ?to - place))
  (:action go
    :parameters (?from ?to - place)
    :precondition (and (robot-at ?from) (nav ?from ?to))
    :effect (and (not (robot-at ?from)) (robot-at ?to))))

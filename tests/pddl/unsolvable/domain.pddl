; Every move spends the battery and only a charger restores it. The delete relaxation
; ignores the spent battery, so unsolvability shows only when the search space is exhausted.
(define (domain battery)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (robot-at ?p - place) (nav ?from ?to - place) (charged) (charger-at ?p - place))
  (:action go
    :parameters (?from ?to - place)
    :precondition (and (robot-at ?from) (nav ?from ?to) (charged))
    :effect (and (not (robot-at ?from)) (robot-at ?to) (not (charged))))
  (:action recharge
    :parameters (?p - place)
    :precondition (and (robot-at ?p) (charger-at ?p))
    :effect (charged)))

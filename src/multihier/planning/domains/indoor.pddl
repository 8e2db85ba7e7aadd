; The indoor domain of multihier (Sec. IV of the paper): a robot moves between distinctive
; places and doors; people open and unlock doors and hand over keys.
;
; Every parameter is typed with the root type `symbol`, so that the same operators apply at
; abstract levels, where an object is a supervertex of type `region` (or its members' common
; type). The relations (nav, at, holds, in, opens) keep the roles apart at every level.
; Action costs: `go` costs the nav edge's weight, scaled to an integer (`dist`); the actions
; a person performs cost 1.
(define (domain indoor)
  (:requirements :typing :negative-preconditions :action-costs)
  (:types
    place door person key keybox region - symbol
    symbol - object)
  (:predicates
    (robot-at ?p - symbol)
    (nav ?from ?to - symbol)
    (closed ?d - symbol)
    (locked ?d - symbol)
    (holding ?k - symbol)
    (at ?o ?p - symbol)
    (holds ?p ?k - symbol)
    (in ?k ?b - symbol)
    (opens ?k ?d - symbol))
  (:functions
    (total-cost) - number
    (dist ?from ?to - symbol) - number)

  (:action go
    :parameters (?from - symbol ?to - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?to) (not (closed ?to)))
    :effect (and (not (robot-at ?from)) (robot-at ?to)
                 (increase (total-cost) (dist ?from ?to))))

  (:action open
    :parameters (?door - symbol ?from - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?door) (closed ?door) (not (locked ?door)))
    :effect (and (not (closed ?door))
                 (increase (total-cost) 1)))

  (:action unlock
    :parameters (?door - symbol ?key - symbol ?from - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?door) (locked ?door) (holding ?key)
                       (opens ?key ?door))
    :effect (and (not (locked ?door)) (not (closed ?door))
                 (increase (total-cost) 1)))

  (:action take
    :parameters (?key - symbol ?box - symbol ?place - symbol)
    :precondition (and (robot-at ?place) (at ?box ?place) (in ?key ?box))
    :effect (and (holding ?key) (not (in ?key ?box))
                 (increase (total-cost) 1)))

  (:action ask
    :parameters (?person - symbol ?key - symbol ?place - symbol)
    :precondition (and (robot-at ?place) (at ?person ?place) (holds ?person ?key))
    :effect (and (holding ?key) (not (holds ?person ?key))
                 (increase (total-cost) 1)))
)

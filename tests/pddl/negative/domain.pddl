; Negative preconditions and a type hierarchy as in the indoor domain: the robot cannot
; enter a closed door, and a locked door must be unlocked with a key taken from a box.
(define (domain doors)
  (:requirements :strips :typing :negative-preconditions)
  (:types symbol - object place door key keybox - symbol)
  (:predicates (robot-at ?p - symbol) (nav ?from ?to - symbol) (closed ?d - symbol)
               (locked ?d - door) (holding ?k - key) (opens ?k - key ?d - door)
               (at ?b - keybox ?p - place) (in ?k - key ?b - keybox))
  (:action go
    :parameters (?from ?to - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?to) (not (closed ?to)))
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action open
    :parameters (?door - door ?from - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?door) (closed ?door) (not (locked ?door)))
    :effect (not (closed ?door)))
  (:action unlock
    :parameters (?door - door ?key - key ?from - symbol)
    :precondition (and (robot-at ?from) (nav ?from ?door) (locked ?door) (holding ?key)
                       (opens ?key ?door))
    :effect (and (not (locked ?door)) (not (closed ?door))))
  (:action take
    :parameters (?key - key ?box - keybox ?place - place)
    :precondition (and (robot-at ?place) (at ?box ?place) (in ?key ?box))
    :effect (and (holding ?key) (not (in ?key ?box)))))

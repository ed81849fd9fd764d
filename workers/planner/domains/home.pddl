; foresight's home domain: a robot moves between receptacles (move cost = grid path length
; between access poses) and picks and places objects, one at a time; receptacles hold at most
; 7 objects (counted with the static successor relation over count objects n0..n7).
(define (domain home)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
  (:types
    location item count - object
    container - location)
  (:predicates
    (robot-at ?l - location)
    (at ?i - item ?c - container)
    (holding ?i - item)
    (hand-free)
    (allowed ?i - item ?c - container)
    (load ?c - container ?n - count)
    (next ?n ?m - count))
  (:functions
    (distance ?from ?to - location) - number
    (total-cost) - number)

  (:action move
    :parameters (?from ?to - location)
    :precondition (and (robot-at ?from) (not (= ?from ?to)))
    :effect (and (not (robot-at ?from)) (robot-at ?to)
                 (increase (total-cost) (distance ?from ?to))))

  (:action pick
    :parameters (?i - item ?c - container ?n ?m - count)
    :precondition (and (robot-at ?c) (at ?i ?c) (hand-free) (load ?c ?m) (next ?n ?m))
    :effect (and (not (at ?i ?c)) (holding ?i) (not (hand-free))
                 (not (load ?c ?m)) (load ?c ?n)
                 (increase (total-cost) 100)))

  (:action place
    :parameters (?i - item ?c - container ?n ?m - count)
    :precondition (and (robot-at ?c) (holding ?i) (allowed ?i ?c) (load ?c ?n) (next ?n ?m))
    :effect (and (at ?i ?c) (not (holding ?i)) (hand-free)
                 (not (load ?c ?n)) (load ?c ?m)
                 (increase (total-cost) 100))))

within UserModels.Blocks;
type Mode = enumeration(Slow "slow decay", Fast "fast decay") "Decay mode";

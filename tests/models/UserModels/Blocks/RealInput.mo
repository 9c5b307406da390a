within UserModels.Blocks;
connector RealInput = input Real "Real input signal";
